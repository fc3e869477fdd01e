#include "tarsus/render/screenshot.h"

#include "tarsus/render/gl.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <cstring>

#include "tarsus/core/atomic_file.h"

namespace tarsus::render {

Image readBackBuffer(int w, int h) {
    Image img;
    img.width = w;
    img.height = h;
    img.rgb.resize(size_t(w) * size_t(h) * 3);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    std::vector<uint8_t> raw(img.rgb.size());
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, raw.data());
    const size_t row = size_t(w) * 3;
    for (int y = 0; y < h; ++y)  // GL's first row is the bottom one
        std::memcpy(&img.rgb[size_t(y) * row], &raw[size_t(h - 1 - y) * row], row);
    return img;
}

Status savePng(const std::string& path, const Image& image) {
    if (image.width <= 0 || image.height <= 0 ||
        image.rgb.size() != size_t(image.width) * size_t(image.height) * 3)
        return Error{path + ": cannot save an empty or inconsistent image"};
    std::string bytes;
    auto sink = [](void* ctx, void* data, int size) {
        static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size_t(size));
    };
    if (!stbi_write_png_to_func(sink, &bytes, image.width, image.height, 3, image.rgb.data(),
                                image.width * 3))
        return Error{path + ": PNG encoding failed"};
    return writeFileAtomic(path, bytes);
}

Result<Image> loadPng(const std::string& path) {
    auto data = readFile(path);
    if (!data) return Error{data.error()};
    int w = 0, h = 0, n = 0;
    unsigned char* px = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(data->data()),
                                              int(data->size()), &w, &h, &n, 3);
    if (!px) return Error{path + ": not a readable image: " + stbi_failure_reason()};
    Image img;
    img.width = w;
    img.height = h;
    img.rgb.assign(px, px + size_t(w) * size_t(h) * 3);
    stbi_image_free(px);
    return img;
}

}  // namespace tarsus::render
