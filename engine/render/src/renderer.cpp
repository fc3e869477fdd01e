#include "tarsus/render/renderer.h"

#include <cstddef>
#include <vector>

#include "tarsus/render/shader.h"

namespace tarsus::render {
namespace {

// Shared lighting: a sun, a sky/ground hemisphere ambient and distance fog.
#define TARSUS_LIGHTING                                        \
    "uniform vec3 u_eye; uniform vec3 u_sky;\n"                \
    "vec3 shade(vec3 albedo, vec3 n, vec3 p) {\n"              \
    "  vec3 sun = normalize(vec3(0.45, 0.8, 0.35));\n"         \
    "  float diff = max(dot(n, sun), 0.0);\n"                  \
    "  float hemi = 0.5 + 0.5 * n.y;\n"                        \
    "  vec3 c = albedo * (0.25 + 0.2 * hemi + 0.75 * diff);\n" \
    "  float d = length(p - u_eye);\n"                         \
    "  float fog = 1.0 - exp(-d * 0.004);\n"                   \
    "  return mix(c, u_sky, clamp(fog, 0.0, 0.8));\n"          \
    "}\n"

const char* kTerrainVs = R"(#version 330 core
layout(location=0) in vec3 a_pos; layout(location=1) in vec3 a_normal;
uniform mat4 u_vp; out vec3 v_pos; out vec3 v_normal;
void main() { v_pos = a_pos; v_normal = a_normal; gl_Position = u_vp * vec4(a_pos, 1.0); }
)";
const char* kTerrainFs = "#version 330 core\n" TARSUS_LIGHTING R"(
in vec3 v_pos; in vec3 v_normal; out vec4 o_color;
uniform float u_min_h; uniform float u_max_h;
void main() {
  vec3 n = normalize(v_normal);
  float h = clamp((v_pos.y - u_min_h) / max(u_max_h - u_min_h, 1e-3), 0.0, 1.0);
  vec3 low = vec3(0.36, 0.42, 0.30), mid = vec3(0.55, 0.50, 0.38), high = vec3(0.80, 0.78, 0.74);
  vec3 albedo = h < 0.5 ? mix(low, mid, h * 2.0) : mix(mid, high, h * 2.0 - 1.0);
  // Steep faces darker, like rock.
  albedo *= mix(0.7, 1.0, smoothstep(0.5, 0.9, n.y));
  // A one-metre grid, anti-aliased with screen-space derivatives.
  vec2 g = abs(fract(v_pos.xz - 0.5) - 0.5) / max(fwidth(v_pos.xz), vec2(1e-4));
  float line = 1.0 - min(min(g.x, g.y), 1.0);
  albedo = mix(albedo, albedo * 0.6, line * 0.6);
  o_color = vec4(shade(albedo, n, v_pos), 1.0);
}
)";

const char* kCapsuleVs = R"(#version 330 core
layout(location=0) in vec3 a_offset; layout(location=1) in float a_end;
layout(location=2) in vec4 i_a_radius; layout(location=3) in vec3 i_b;
layout(location=4) in vec4 i_color;
uniform mat4 u_vp; out vec3 v_pos; out vec3 v_normal; out vec4 v_color;
void main() {
  vec3 a = i_a_radius.xyz, b = i_b; float r = i_a_radius.w;
  vec3 axis = b - a; float len = length(axis);
  vec3 y = len > 1e-7 ? axis / len : vec3(0.0, 1.0, 0.0);
  vec3 h = abs(y.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 x = normalize(cross(h, y)); vec3 z = cross(x, y);
  vec3 n = x * a_offset.x + y * a_offset.y + z * a_offset.z;
  vec3 p = mix(a, b, a_end) + r * n;
  v_pos = p; v_normal = n; v_color = i_color;
  gl_Position = u_vp * vec4(p, 1.0);
}
)";

const char* kMeshVs = R"(#version 330 core
layout(location=0) in vec3 a_pos; layout(location=1) in vec3 a_normal;
layout(location=2) in vec4 i_m0; layout(location=3) in vec4 i_m1;
layout(location=4) in vec4 i_m2; layout(location=5) in vec4 i_m3;
layout(location=6) in vec4 i_color;
uniform mat4 u_vp; out vec3 v_pos; out vec3 v_normal; out vec4 v_color;
void main() {
  mat4 m = mat4(i_m0, i_m1, i_m2, i_m3);
  vec4 p = m * vec4(a_pos, 1.0);
  v_pos = p.xyz; v_normal = transpose(inverse(mat3(m))) * a_normal; v_color = i_color;
  gl_Position = u_vp * p;
}
)";

const char* kLitFs = "#version 330 core\n" TARSUS_LIGHTING R"(
in vec3 v_pos; in vec3 v_normal; in vec4 v_color; out vec4 o_color;
void main() { o_color = vec4(shade(v_color.rgb, normalize(v_normal), v_pos), v_color.a); }
)";

const char* kLineVs = R"(#version 330 core
layout(location=0) in vec3 a_pos; layout(location=1) in vec4 a_color; layout(location=2) in float a_size;
uniform mat4 u_vp; out vec4 v_color;
void main() { v_color = a_color; gl_PointSize = a_size; gl_Position = u_vp * vec4(a_pos, 1.0); }
)";
const char* kLineFs = R"(#version 330 core
in vec4 v_color; out vec4 o_color; void main() { o_color = v_color; }
)";

struct PN {
    vec3 p, n;
};

void uploadMesh(GLuint vao, GLuint vbo, GLuint ibo, const void* verts, size_t vbytes,
                const std::vector<uint32_t>& idx) {
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vbytes), verts, GL_STATIC_DRAW);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(idx.size() * 4), idx.data(), GL_STATIC_DRAW);
}

void setupPn(GLuint vao) {
    glBindVertexArray(vao);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(PN), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(PN),
                          reinterpret_cast<void*>(offsetof(PN, n)));
}

// Model-matrix instances at locations 2..5 and a colour at 6.
void setupMeshInstances(GLuint vao, GLuint ivbo) {
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, ivbo);
    for (int c = 0; c < 4; ++c) {
        glEnableVertexAttribArray(GLuint(2 + c));
        glVertexAttribPointer(GLuint(2 + c), 4, GL_FLOAT, GL_FALSE, sizeof(MeshInstance),
                              reinterpret_cast<void*>(size_t(c) * 16));
        glVertexAttribDivisor(GLuint(2 + c), 1);
    }
    glEnableVertexAttribArray(6);
    glVertexAttribPointer(6, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(MeshInstance),
                          reinterpret_cast<void*>(offsetof(MeshInstance, color)));
    glVertexAttribDivisor(6, 1);
}

void uniformMat4(GLuint prog, const char* name, const mat4& m) {
    glUniformMatrix4fv(glGetUniformLocation(prog, name), 1, GL_FALSE, &m[0][0]);
}

}  // namespace

Result<std::unique_ptr<Renderer>> Renderer::create() {
    std::unique_ptr<Renderer> r(new Renderer());
    auto t = buildProgram("terrain", kTerrainVs, kTerrainFs);
    if (!t) return Error{t.error()};
    r->terrain_prog_ = *t;
    auto c = buildProgram("capsule", kCapsuleVs, kLitFs);
    if (!c) return Error{c.error()};
    r->capsule_prog_ = *c;
    auto m = buildProgram("mesh", kMeshVs, kLitFs);
    if (!m) return Error{m.error()};
    r->mesh_prog_ = *m;
    auto l = buildProgram("line", kLineVs, kLineFs);
    if (!l) return Error{l.error()};
    r->line_prog_ = *l;

    for (Mesh* mesh : {&r->terrain_, &r->capsule_, &r->sphere_, &r->cube_}) {
        glGenVertexArrays(1, &mesh->vao);
        glGenBuffers(1, &mesh->vbo);
        glGenBuffers(1, &mesh->ibo);
        glGenBuffers(1, &mesh->instance_vbo);
    }

    // Unit capsule: rings of unit offsets; the lower hemisphere and ring hang on end 0,
    // the upper ones on end 1.
    {
        const int sectors = 12, half_rings = 4;
        struct CV {
            vec3 offset;
            float end;
        };
        std::vector<CV> v;
        std::vector<uint32_t> idx;
        // Rings from the bottom pole to the top pole: 2*half_rings + 2 rings (the
        // equator is duplicated, once for each end, which forms the cylinder).
        std::vector<std::pair<float, float>> rings;  // (polar angle, end)
        for (int i = 0; i <= half_rings; ++i)
            rings.push_back({kPi - float(i) * kPi / 2 / half_rings, 0.0f});
        for (int i = 0; i <= half_rings; ++i)
            rings.push_back({kPi / 2 - float(i) * kPi / 2 / half_rings, 1.0f});
        for (auto [theta, end] : rings)
            for (int s = 0; s <= sectors; ++s) {
                const float phi = float(s) * kTwoPi / sectors;
                v.push_back({vec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                                  std::sin(theta) * std::sin(phi)),
                             end});
            }
        const int row = sectors + 1;
        for (size_t rr = 0; rr + 1 < rings.size(); ++rr)
            for (int s = 0; s < sectors; ++s) {
                const uint32_t a = uint32_t(rr * row + s), b = a + 1, cc = a + row, d = cc + 1;
                idx.insert(idx.end(), {a, cc, b, b, cc, d});
            }
        uploadMesh(r->capsule_.vao, r->capsule_.vbo, r->capsule_.ibo, v.data(),
                   v.size() * sizeof(CV), idx);
        r->capsule_.index_count = GLsizei(idx.size());
        glEnableVertexAttribArray(0);
        glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(CV), nullptr);
        glEnableVertexAttribArray(1);
        glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, sizeof(CV), reinterpret_cast<void*>(12));
        glBindBuffer(GL_ARRAY_BUFFER, r->capsule_.instance_vbo);
        glEnableVertexAttribArray(2);
        glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(CapsuleInstance), nullptr);
        glVertexAttribDivisor(2, 1);
        glEnableVertexAttribArray(3);
        glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, sizeof(CapsuleInstance),
                              reinterpret_cast<void*>(offsetof(CapsuleInstance, b_ws)));
        glVertexAttribDivisor(3, 1);
        glEnableVertexAttribArray(4);
        glVertexAttribPointer(4, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(CapsuleInstance),
                              reinterpret_cast<void*>(offsetof(CapsuleInstance, color)));
        glVertexAttribDivisor(4, 1);
    }
    // Unit sphere.
    {
        const int sectors = 16, rings = 10;
        std::vector<PN> v;
        std::vector<uint32_t> idx;
        for (int i = 0; i <= rings; ++i) {
            const float theta = float(i) * kPi / rings;
            for (int s = 0; s <= sectors; ++s) {
                const float phi = float(s) * kTwoPi / sectors;
                const vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta),
                             std::sin(theta) * std::sin(phi));
                v.push_back({n, n});
            }
        }
        for (int i = 0; i < rings; ++i)
            for (int s = 0; s < sectors; ++s) {
                const uint32_t a = uint32_t(i * (sectors + 1) + s), b = a + 1;
                const uint32_t c2 = a + uint32_t(sectors + 1), d = c2 + 1;
                idx.insert(idx.end(), {a, b, c2, b, d, c2});
            }
        uploadMesh(r->sphere_.vao, r->sphere_.vbo, r->sphere_.ibo, v.data(), v.size() * sizeof(PN),
                   idx);
        r->sphere_.index_count = GLsizei(idx.size());
        setupPn(r->sphere_.vao);
        setupMeshInstances(r->sphere_.vao, r->sphere_.instance_vbo);
    }
    // Unit cube [-1,1]^3 with flat normals.
    {
        std::vector<PN> v;
        std::vector<uint32_t> idx;
        for (int axis = 0; axis < 3; ++axis)
            for (float sgn : {-1.0f, 1.0f}) {
                vec3 n(0.0f);
                n[axis] = sgn;
                const vec3 u = vec3(n.y, n.z, n.x) * sgn, w = glm::cross(n, u);
                const uint32_t base = uint32_t(v.size());
                for (auto [a, b] : {std::pair{-1.f, -1.f}, {1.f, -1.f}, {1.f, 1.f}, {-1.f, 1.f}})
                    v.push_back({n + u * a + w * b, n});
                idx.insert(idx.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
            }
        uploadMesh(r->cube_.vao, r->cube_.vbo, r->cube_.ibo, v.data(), v.size() * sizeof(PN), idx);
        r->cube_.index_count = GLsizei(idx.size());
        setupPn(r->cube_.vao);
        setupMeshInstances(r->cube_.vao, r->cube_.instance_vbo);
    }
    // Lines and points share a layout: position, colour, size.
    glGenVertexArrays(1, &r->line_vao_);
    glGenBuffers(1, &r->line_vbo_);
    glBindVertexArray(r->line_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, r->line_vbo_);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(LineVertex), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(LineVertex),
                          reinterpret_cast<void*>(12));
    glVertexAttrib1f(2, 1.0f);
    glGenVertexArrays(1, &r->point_vao_);
    glGenBuffers(1, &r->point_vbo_);
    glBindVertexArray(r->point_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, r->point_vbo_);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(PointVertex), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(PointVertex),
                          reinterpret_cast<void*>(12));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, sizeof(PointVertex),
                          reinterpret_cast<void*>(16));
    glBindVertexArray(0);
    return r;
}

Renderer::~Renderer() {
    for (Mesh* mesh : {&terrain_, &capsule_, &sphere_, &cube_}) {
        glDeleteVertexArrays(1, &mesh->vao);
        GLuint bufs[3] = {mesh->vbo, mesh->ibo, mesh->instance_vbo};
        glDeleteBuffers(3, bufs);
    }
    glDeleteVertexArrays(1, &line_vao_);
    glDeleteBuffers(1, &line_vbo_);
    glDeleteVertexArrays(1, &point_vao_);
    glDeleteBuffers(1, &point_vbo_);
    for (GLuint p : {terrain_prog_, capsule_prog_, mesh_prog_, line_prog_}) glDeleteProgram(p);
}

void Renderer::setTerrain(std::span<const vec3> positions, std::span<const vec3> normals,
                          std::span<const uint32_t> indices) {
    std::vector<PN> v(positions.size());
    float lo = 1e30f, hi = -1e30f;
    for (size_t i = 0; i < positions.size(); ++i) {
        v[i].p = positions[i];
        v[i].n = i < normals.size() ? normals[i] : vec3(0, 1, 0);
        lo = std::min(lo, positions[i].y);
        hi = std::max(hi, positions[i].y);
    }
    std::vector<uint32_t> idx(indices.begin(), indices.end());
    uploadMesh(terrain_.vao, terrain_.vbo, terrain_.ibo, v.data(), v.size() * sizeof(PN), idx);
    setupPn(terrain_.vao);
    terrain_.index_count = GLsizei(idx.size());
    glUseProgram(terrain_prog_);
    glUniform1f(glGetUniformLocation(terrain_prog_, "u_min_h"), positions.empty() ? 0.0f : lo);
    glUniform1f(glGetUniformLocation(terrain_prog_, "u_max_h"), positions.empty() ? 1.0f : hi);
}

void Renderer::beginFrame(const OrbitCamera& camera, int w, int h, const vec3& sky) {
    stats_ = {};
    glViewport(0, 0, w, h);
    glClearColor(sky.x, sky.y, sky.z, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    view_proj_ = camera.projection(float(w) / float(std::max(h, 1))) * camera.view();
    eye_ws_ = camera.eye();
    sky_ = sky;
    for (GLuint p : {terrain_prog_, capsule_prog_, mesh_prog_}) {
        glUseProgram(p);
        uniformMat4(p, "u_vp", view_proj_);
        glUniform3fv(glGetUniformLocation(p, "u_eye"), 1, &eye_ws_[0]);
        glUniform3fv(glGetUniformLocation(p, "u_sky"), 1, &sky_[0]);
    }
    glUseProgram(line_prog_);
    uniformMat4(line_prog_, "u_vp", view_proj_);
}

void Renderer::drawTerrain() {
    if (terrain_.index_count == 0) return;
    glDisable(GL_CULL_FACE);  // loaded meshes may wind either way
    glUseProgram(terrain_prog_);
    glBindVertexArray(terrain_.vao);
    glDrawElements(GL_TRIANGLES, terrain_.index_count, GL_UNSIGNED_INT, nullptr);
    glEnable(GL_CULL_FACE);
    ++stats_.draw_calls;
    stats_.terrain_triangles = uint32_t(terrain_.index_count / 3);
}

void Renderer::streamInstances(Mesh& mesh, const void* data, size_t bytes) {
    glBindBuffer(GL_ARRAY_BUFFER, mesh.instance_vbo);
    if (bytes > mesh.instance_capacity) {
        mesh.instance_capacity = std::max(bytes, mesh.instance_capacity * 2);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(mesh.instance_capacity), nullptr, GL_STREAM_DRAW);
    }
    glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(bytes), data);
}

void Renderer::drawCapsules(std::span<const CapsuleInstance> capsules) {
    if (capsules.empty()) return;
    glUseProgram(capsule_prog_);
    glBindVertexArray(capsule_.vao);
    streamInstances(capsule_, capsules.data(), capsules.size_bytes());
    glDrawElementsInstanced(GL_TRIANGLES, capsule_.index_count, GL_UNSIGNED_INT, nullptr,
                            GLsizei(capsules.size()));
    ++stats_.draw_calls;
    stats_.instances += uint32_t(capsules.size());
}

void Renderer::drawInstancedMeshes(Mesh& mesh, std::span<const MeshInstance> instances) {
    if (instances.empty()) return;
    glUseProgram(mesh_prog_);
    glBindVertexArray(mesh.vao);
    streamInstances(mesh, instances.data(), instances.size_bytes());
    glDrawElementsInstanced(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr,
                            GLsizei(instances.size()));
    ++stats_.draw_calls;
    stats_.instances += uint32_t(instances.size());
}

void Renderer::drawEllipsoids(std::span<const MeshInstance> e) { drawInstancedMeshes(sphere_, e); }
void Renderer::drawBoxes(std::span<const MeshInstance> b) { drawInstancedMeshes(cube_, b); }

void Renderer::drawLines(std::span<const LineVertex> vertices, bool depth_test) {
    if (vertices.size() < 2) return;
    glUseProgram(line_prog_);
    glBindVertexArray(line_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, line_vbo_);
    if (vertices.size_bytes() > line_capacity_) {
        line_capacity_ = std::max(vertices.size_bytes(), line_capacity_ * 2);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(line_capacity_), nullptr, GL_STREAM_DRAW);
    }
    glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(vertices.size_bytes()), vertices.data());
    if (!depth_test) glDisable(GL_DEPTH_TEST);
    glDrawArrays(GL_LINES, 0, GLsizei(vertices.size() & ~size_t(1)));
    glEnable(GL_DEPTH_TEST);
    ++stats_.draw_calls;
}

void Renderer::drawPoints(std::span<const PointVertex> points) {
    if (points.empty()) return;
    glEnable(GL_PROGRAM_POINT_SIZE);
    glUseProgram(line_prog_);
    glBindVertexArray(point_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, point_vbo_);
    if (points.size_bytes() > point_capacity_) {
        point_capacity_ = std::max(points.size_bytes(), point_capacity_ * 2);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(point_capacity_), nullptr, GL_STREAM_DRAW);
    }
    glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(points.size_bytes()), points.data());
    glDrawArrays(GL_POINTS, 0, GLsizei(points.size()));
    ++stats_.draw_calls;
}

}  // namespace tarsus::render
