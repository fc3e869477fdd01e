#pragma once
// Screenshots: read the back buffer (before swapping), flip rows, write a PNG through
// stb_image_write, saved atomically.

#include <cstdint>
#include <string>
#include <vector>

#include "tarsus/core/result.h"

namespace tarsus::render {

struct Image {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;  ///< row-major from the top row, 3 bytes a pixel
};

/// Reads the current back buffer of the bound default framebuffer.
Image readBackBuffer(int width_px, int height_px);
/// Encodes to PNG and writes atomically. Errors name the path.
Status savePng(const std::string& path, const Image& image);
/// Decodes a PNG (for tests and tools). Errors name the path.
Result<Image> loadPng(const std::string& path);

}  // namespace tarsus::render
