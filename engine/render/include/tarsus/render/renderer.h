#pragma once
// The renderer: a lit terrain (normals, height colours and a metre grid), creatures as
// instanced capsules and ellipsoids, boxes for obstacles, and debug lines and points.
// One draw call per primitive kind per frame, so 10,000 creatures stay interactive.
// OpenGL 3.3 core; runs on Mesa llvmpipe under Xvfb.

#include <cstdint>
#include <memory>
#include <span>

#include "tarsus/core/debug_draw.h"
#include "tarsus/core/math.h"
#include "tarsus/core/result.h"
#include "tarsus/render/camera.h"
#include "tarsus/render/gl.h"

namespace tarsus::render {

/// A capsule from a to b. 32 bytes.
struct CapsuleInstance {
    vec3 a_ws;       ///< unit: meter
    float radius_m;  ///< unit: meter
    vec3 b_ws;       ///< unit: meter
    Color color;     ///< 0xAABBGGRR
};
static_assert(sizeof(CapsuleInstance) == 32);

/// A unit sphere or unit cube ([-1,1]^3) placed by a model matrix (scale = radii or
/// half-extents). 80 bytes.
struct MeshInstance {
    mat4 model_ws;
    Color color;
    uint32_t pad_[3] = {0, 0, 0};
};
static_assert(sizeof(MeshInstance) == 80);

struct LineVertex {
    vec3 p_ws;
    Color color;
};
struct PointVertex {
    vec3 p_ws;
    Color color;
    float size_px;
};

struct RenderStats {
    uint32_t draw_calls = 0;
    uint32_t instances = 0;
    uint32_t terrain_triangles = 0;
};

class Renderer {
public:
    /// Compiles the shaders and builds the template meshes. Needs a current GL 3.3 context.
    static Result<std::unique_ptr<Renderer>> create();
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// Uploads a triangle mesh as the terrain (replaces the previous one).
    void setTerrain(std::span<const vec3> positions_ws, std::span<const vec3> normals_ws,
                    std::span<const uint32_t> triangle_indices);

    /// Clears, sets the viewport and the camera for the frame.
    void beginFrame(const OrbitCamera& camera, int width_px, int height_px, const vec3& sky);
    void drawTerrain();
    void drawCapsules(std::span<const CapsuleInstance> capsules);
    void drawEllipsoids(std::span<const MeshInstance> ellipsoids);
    void drawBoxes(std::span<const MeshInstance> boxes);
    /// Line list: vertices 2i and 2i+1 make a segment.
    void drawLines(std::span<const LineVertex> vertices, bool depth_test = true);
    void drawPoints(std::span<const PointVertex> points);

    const RenderStats& stats() const { return stats_; }
    const mat4& viewProjection() const { return view_proj_; }

private:
    Renderer() = default;
    struct Mesh {
        GLuint vao = 0, vbo = 0, ibo = 0, instance_vbo = 0;
        GLsizei index_count = 0;
        size_t instance_capacity = 0;
    };
    void drawInstancedMeshes(Mesh& mesh, std::span<const MeshInstance> instances);
    void streamInstances(Mesh& mesh, const void* data, size_t bytes);

    GLuint terrain_prog_ = 0, capsule_prog_ = 0, mesh_prog_ = 0, line_prog_ = 0;
    Mesh terrain_, capsule_, sphere_, cube_;
    GLuint line_vao_ = 0, line_vbo_ = 0;
    size_t line_capacity_ = 0;
    GLuint point_vao_ = 0, point_vbo_ = 0;
    size_t point_capacity_ = 0;
    mat4 view_proj_{1.0f};
    vec3 eye_ws_{0.0f};
    vec3 sky_{0.5f};
    RenderStats stats_;
};

}  // namespace tarsus::render
