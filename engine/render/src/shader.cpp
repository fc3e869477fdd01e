#include "tarsus/render/shader.h"

#include <vector>

namespace tarsus::render {
namespace {
Result<GLuint> compile(const std::string& name, GLenum stage, const char* src) {
    const GLuint s = glCreateShader(stage);
    glShaderSource(s, 1, &src, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
        std::vector<char> log(size_t(std::max(len, 1)));
        glGetShaderInfoLog(s, len, nullptr, log.data());
        glDeleteShader(s);
        std::string msg(log.data());
        for (char& c : msg)
            if (c == '\n') c = ' ';
        return Error{"shader " + name + (stage == GL_VERTEX_SHADER ? " (vertex)" : " (fragment)") +
                     ": " + msg};
    }
    return s;
}
}  // namespace

Result<GLuint> buildProgram(const std::string& name, const char* vs, const char* fs) {
    auto v = compile(name, GL_VERTEX_SHADER, vs);
    if (!v) return Error{v.error()};
    auto f = compile(name, GL_FRAGMENT_SHADER, fs);
    if (!f) {
        glDeleteShader(*v);
        return Error{f.error()};
    }
    const GLuint p = glCreateProgram();
    glAttachShader(p, *v);
    glAttachShader(p, *f);
    glLinkProgram(p);
    glDeleteShader(*v);
    glDeleteShader(*f);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[1024] = {};
        glGetProgramInfoLog(p, sizeof log, nullptr, log);
        glDeleteProgram(p);
        return Error{"shader " + name + " (link): " + log};
    }
    return p;
}

}  // namespace tarsus::render
