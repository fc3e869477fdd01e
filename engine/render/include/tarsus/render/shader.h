#pragma once
// GLSL program compilation with error messages that name the stage and the log.

#include <string>

#include "tarsus/core/result.h"
#include "tarsus/render/gl.h"

namespace tarsus::render {

/// Compiles and links a vertex + fragment program. Errors name the program and stage.
Result<GLuint> buildProgram(const std::string& name, const char* vertex_src,
                            const char* fragment_src);

}  // namespace tarsus::render
