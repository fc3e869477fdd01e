#pragma once
// Recording walks to glTF 2.0 (.glb or .gltf), for Blender, game engines and any other
// glTF reader.
//
// Every creature becomes a skinned mesh (its body parts as ellipsoids and its leg
// segments as capsules, sized from its description) over a joint hierarchy named after
// it: `spider_3/body` (body segment 0; `body_1`, `body_2`... for segmented bodies, each a
// child of the one before), then for each leg its hip frame `spider_3/leg_L2`, its bones
// `spider_3/leg_L2/coxa`, `.../femur`, `.../tibia`, `.../tarsus` and the foot's tip
// `spider_3/leg_L2/foot`. The file has one animation, "walk", with a key per recorded
// frame for every joint that moves (body segments: translation and rotation; bones:
// rotation), optionally reduced (ExportSettings::tolerance_mm). Units are metres, +Y is up
// and the world axes are tarsus's: a glTF reader needs no conversion. A creature bound to
// a rig (bindRig) is written with the rig's own nodes, meshes, materials and skins instead,
// its bones driven by the walk (see rig.h). Terrain and obstacles are optional
// (addStaticMesh, addObstacle; moving obstacles get an animation channel).
//
// Usage (the demo's record toggle, tarsus-sim --gltf):
//   gltf::Recorder rec;
//   rec.start("walk.glb");
//   each frame, after crowd.step(dt):  rec.recordFrame(crowd, t_s, &world);
//   auto stats = rec.stop();           // writes the file atomically; errors name it
//
// recordFrame costs a few microseconds per creature and keeps about 16 bytes per moving
// bone per frame in memory (memoryBytes()); stop() builds and writes the file.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tarsus/core/result.h"
#include "tarsus/locomotion/crowd.h"
#include "tarsus/world/ground_query.h"
#include "tarsus/world/triangle_mesh.h"

namespace tarsus::gltf {

class RigBinding;

struct ExportSettings {
    /// Animation samples per second: a frame is recorded when at least 1 / sample_hz
    /// seconds passed since the last one recorded. 0 records every frame given. unit: Hz;
    /// >= 0. default 0
    float sample_hz = 0.0f;
    /// Keyframe reduction: 0 keeps every sample; > 0 drops keys as long as every joint,
    /// at every recorded frame, stays within this distance of where the unreduced
    /// animation has it (a bound on the sum over its ancestors, so it holds however the
    /// errors of a chain add up). unit: millimetre; >= 0. default 0
    float tolerance_mm = 0.0f;
    /// Frames the recording is expected to hold, if known (tarsus-sim knows): moving
    /// channels reserve that much up front instead of growing. 0: unknown. default 0
    size_t frames_hint = 0;
};

/// What stop() wrote.
struct ExportStats {
    std::string path;           ///< the file written
    size_t creatures = 0;       ///< creature instances
    size_t frames = 0;          ///< recorded frames
    double seconds = 0.0;       ///< time from the first to the last frame. unit: second
    size_t nodes = 0;           ///< glTF nodes
    size_t joints = 0;          ///< skin joints, summed over the skins
    size_t channels = 0;        ///< animation channels
    size_t keys = 0;            ///< keyframes written, summed over the channels
    size_t keys_unreduced = 0;  ///< keyframes before reduction
    size_t bytes = 0;           ///< file size. unit: byte
    double build_s = 0.0;       ///< time to build the glTF model (reduction included). unit: s
    double write_s = 0.0;       ///< time to serialise and write the file. unit: second
};

/// Name of bone k (0 at the hip) of a leg with n bones (2..6) in exported files:
/// "femur", "tibia" (2); "coxa", "femur", "tibia" (3); with "tarsus" (4); "coxa",
/// "trochanter", "femur", "tibia", "tarsus" (5); "coxa", "trochanter", "femur",
/// "patella", "tibia", "tarsus" (6). "bone" out of range.
const char* legBoneName(size_t k, size_t n);

class Recorder {
public:
    explicit Recorder(ExportSettings settings = {});
    ~Recorder();
    Recorder(const Recorder&) = delete;
    Recorder& operator=(const Recorder&) = delete;

    /// Starts recording into `path` (.glb: binary; otherwise .gltf JSON with the buffer
    /// embedded). Drops anything recorded and not yet written; keeps the settings.
    void start(std::string path);
    bool recording() const;
    const std::string& path() const;
    void setSettings(const ExportSettings& settings);
    const ExportSettings& settings() const;

    /// Static geometry written as it is (world space), e.g. the terrain. `rgba` is
    /// 0xAABBGGRR like a creature's colour.
    void addStaticMesh(std::string name, const world::TriangleMesh& mesh_ws, uint32_t rgba);
    /// An obstacle: its mesh in local coordinates, placed every frame by
    /// ground.geometryTransform(geometry_id) (recordFrame's `ground`); a static one is
    /// placed once. Its transform must be rotation, translation and uniform scale.
    void addObstacle(std::string name, const world::TriangleMesh& mesh_ls, uint32_t geometry_id,
                     bool moves, uint32_t rgba);
    /// Writes creature `id` with a rig's nodes and meshes (call before its first frame).
    void bindRig(loco::CreatureId id, std::shared_ptr<const RigBinding> rig);

    /// Records every creature of the crowd at time t_s (later than the last frame
    /// recorded; earlier or equal times are ignored). Creatures spawned later start
    /// hidden (scale 0) until their first frame; removed ones are hidden after their last.
    /// Ignored when not recording.
    void recordFrame(const loco::Crowd& crowd, double t_s,
                     const world::GroundQuery* ground = nullptr);
    size_t frames() const;
    /// Memory held by the recording. unit: byte
    size_t memoryBytes() const;

    /// Builds the glTF model and writes it atomically (a failed write leaves an old file
    /// intact), then ends the recording. Errors name the file. An empty recording (no
    /// frame) is refused and writes nothing.
    Result<ExportStats> stop();
    /// Ends the recording without writing anything.
    void cancel();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace tarsus::gltf
