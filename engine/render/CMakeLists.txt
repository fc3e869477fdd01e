# tarsus::render — window, camera, terrain and instanced creature drawing, debug
# drawing and screenshots, on GLFW + OpenGL 3.3 core + Dear ImGui 1.86 + stb.
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

# Not installed: a GL window for tarsus's own programs; a host program draws with its own
# renderer (and its link line names the imgui backends' folder of this machine).
tarsus_library(render NO_INSTALL SOURCES
  src/camera.cpp
  src/window.cpp
  src/shader.cpp
  src/renderer.cpp
  src/debug_draw_gl.cpp
  src/screenshot.cpp
)
target_link_libraries(tarsus_render PUBLIC tarsus::core glfw OpenGL::GL PkgConfig::IMGUI)
# libimgui.a holds the GLFW and OpenGL3 backends; their headers are not on pkg-config's path.
target_include_directories(tarsus_render PUBLIC /usr/include/imgui/backends)
target_compile_definitions(tarsus_render PUBLIC GLFW_INCLUDE_NONE GL_GLEXT_PROTOTYPES)
