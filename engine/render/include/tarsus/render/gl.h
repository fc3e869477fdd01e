#pragma once
// OpenGL 3.3 core declarations. GLVND's libGL exports the core entry points, so the
// prototypes of glcorearb.h are enough: no loader library. Include before GLFW.

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#ifndef GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_NONE 1
#endif
#include <GL/glcorearb.h>
