#pragma once
// A GLFW window with an OpenGL 3.3 core context and (optionally) Dear ImGui, following
// the frame loop of ImGui's example_glfw_opengl3: poll, newFrame, draw, render, swap.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "tarsus/core/result.h"

struct GLFWwindow;

namespace tarsus::render {

struct WindowSettings {
    int width_px = 1280;  ///< initial framebuffer width. unit: pixel; >= 1
    int height_px = 720;  ///< initial framebuffer height. unit: pixel; >= 1
    std::string title = "tarsus";
    bool vsync = true;     ///< swap interval 1
    bool imgui = true;     ///< create a Dear ImGui context bound to the window
    bool visible = true;   ///< false: an invisible window (still renders to its back buffer)
    int msaa_samples = 4;  ///< multisampling of the default framebuffer; 0 = off
};

/// A key event as GLFW reports it, kept in order between two frames, so that a program
/// sees every press at any frame rate (polling key state loses a tap shorter than a frame).
struct KeyEvent {
    int key = 0;     ///< GLFW_KEY_*
    int action = 0;  ///< GLFW_PRESS, GLFW_RELEASE or GLFW_REPEAT (auto-repeat while held)
    int mods = 0;    ///< GLFW_MOD_* bits
};

class Window {
public:
    /// Opens a window. Fails with a clear message when there is no display or no
    /// OpenGL 3.3 core context (e.g. "no display: set DISPLAY or run under xvfb-run -a").
    static Result<std::unique_ptr<Window>> create(const WindowSettings& settings);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    bool shouldClose() const;
    void requestClose();
    /// Polls events and starts an ImGui frame when ImGui is on. The key events of this
    /// poll replace the previous frame's (keyEvents()).
    void beginFrame();
    /// Every key event since the previous beginFrame(), in order.
    std::span<const KeyEvent> keyEvents() const { return key_events_; }
    /// Renders ImGui's draw data (when on) into the back buffer. Call before swap.
    void renderUi();
    void swap();

    int framebufferWidth() const;
    int framebufferHeight() const;
    double time() const;
    bool hasImGui() const { return imgui_; }
    GLFWwindow* handle() const { return window_; }
    /// The GL_RENDERER string, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    std::string rendererName() const;

private:
    Window() = default;
    static void onKey(GLFWwindow* w, int key, int scancode, int action, int mods);
    GLFWwindow* window_ = nullptr;
    bool imgui_ = false;
    std::vector<KeyEvent> key_events_, pending_keys_;
};

}  // namespace tarsus::render
