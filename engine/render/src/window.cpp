#include "tarsus/render/window.h"

#include "tarsus/render/gl.h"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <cstdlib>
#include <mutex>
#include <string>

namespace tarsus::render {
namespace {
std::string g_glfw_error;
void onGlfwError(int code, const char* description) {
    g_glfw_error = "GLFW error " + std::to_string(code) + ": " + (description ? description : "");
}
}  // namespace

Result<std::unique_ptr<Window>> Window::create(const WindowSettings& s) {
    if (s.width_px < 1 || s.height_px < 1 || s.width_px > 16384 || s.height_px > 16384)
        return Error{"window size: must be within 1..16384 pixels, got " +
                     std::to_string(s.width_px) + "x" + std::to_string(s.height_px)};
    const char* display = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    if ((!display || !*display) && (!wayland || !*wayland))
        return Error{"no display: set DISPLAY, or run headless under xvfb-run -a"};
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit()) return Error{"cannot initialise GLFW: " + g_glfw_error};
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, s.visible ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_SAMPLES, s.msaa_samples);
    GLFWwindow* w = glfwCreateWindow(s.width_px, s.height_px, s.title.c_str(), nullptr, nullptr);
    if (!w) {
        const std::string why = g_glfw_error;
        glfwTerminate();
        return Error{"cannot open an OpenGL 3.3 core window: " + why};
    }
    glfwMakeContextCurrent(w);
    glfwSwapInterval(s.vsync ? 1 : 0);

    std::unique_ptr<Window> win(new Window());
    win->window_ = w;
    // Ours first: ImGui's backend chains to the callbacks installed before it.
    glfwSetWindowUserPointer(w, win.get());
    glfwSetKeyCallback(w, &Window::onKey);
    if (s.imgui) {
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGuiIO& io = ImGui::GetIO();
        // No imgui.ini next to the user's files: a program that keeps a layout loads and
        // saves it itself (ImGui::LoadIniSettingsFromMemory / SaveIniSettingsToMemory).
        io.IniFilename = nullptr;
        ImGui::StyleColorsDark();
        ImGui_ImplGlfw_InitForOpenGL(w, true);
        ImGui_ImplOpenGL3_Init("#version 330 core");
        win->imgui_ = true;
    }
    return win;
}

Window::~Window() {
    if (imgui_) {
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
}

bool Window::shouldClose() const { return glfwWindowShouldClose(window_) != 0; }
void Window::requestClose() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }

void Window::onKey(GLFWwindow* w, int key, int /*scancode*/, int action, int mods) {
    auto* self = static_cast<Window*>(glfwGetWindowUserPointer(w));
    if (self) self->pending_keys_.push_back({key, action, mods});
}

void Window::beginFrame() {
    pending_keys_.clear();
    glfwPollEvents();
    key_events_.swap(pending_keys_);
    if (imgui_) {
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
    }
}

void Window::renderUi() {
    if (!imgui_) return;
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

void Window::swap() { glfwSwapBuffers(window_); }

int Window::framebufferWidth() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return w;
}
int Window::framebufferHeight() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return h;
}
double Window::time() const { return glfwGetTime(); }

std::string Window::rendererName() const {
    const auto* s = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return s ? s : "unknown";
}

}  // namespace tarsus::render
