#pragma once
// Procedural terrains, seeded and deterministic. Every kind is a height field over the
// square [-size/2, size/2]² in world x and z (y up), built as an ordinary TriangleMesh
// so that it is treated like any loaded terrain downstream.
//
// A terrain's height is the sum of a profile along x (polyline knots, as in
// AnalyticGround; two knots at the same x make a vertical wall: stairs, crevasses) and
// a smooth field over x, z (fBm hills, boulders). The mesh grid has a column at every
// profile knot (two at a wall), so the profile part is represented exactly;
// heightAt() is the exact height of the mesh surface, smoothHeightAt() the function the
// mesh samples (they agree everywhere when the smooth field is zero: flat, ramp,
// stairs, gaps).

#include <optional>
#include <string_view>
#include <vector>

#include "tarsus/core/result.h"
#include "tarsus/world/triangle_mesh.h"

namespace tarsus::world {

enum class TerrainKind : uint8_t {
    kFlat = 0,
    kHills,       ///< rolling hills, fBm of GLM's simplex noise
    kRamp,        ///< flat, a ramp of a given slope, a flat top
    kStairs,      ///< a flight of stairs going up along +x
    kBoulders,    ///< flat ground with rounded boulders
    kGaps,        ///< flat ground cut by deep crevasses across x
    kPlayground,  ///< the default scene: hills, ramp, stairs, a crevasse and boulders
};

/// "flat", "hills", "ramp", "stairs", "boulders", "gaps", "playground".
std::string_view terrainKindName(TerrainKind kind);
std::optional<TerrainKind> parseTerrainKind(std::string_view name);

struct TerrainSettings {
    TerrainKind kind = TerrainKind::kPlayground;  ///< default: playground
    uint64_t seed = 1;     ///< any value; same seed, same terrain. default: 1
    float size_m = 64.0f;  ///< side of the square footprint. unit: meter. (0, 1e5]. default: 64
    int cells = 256;       ///< grid cells per side. [1, 4096]. default: 256

    float hills_amplitude_m = 1.5f;  ///< fBm amplitude. unit: meter. [0, 1000]. default: 1.5
    float hills_wavelength_m =
        16.0f;  ///< wavelength of the first octave. unit: meter. > 0. default: 16
    int hills_octaves =
        4;  ///< fBm octaves, each half the wavelength and amplitude. [1, 12]. default: 4

    float ramp_slope_deg = 20.0f;  ///< ramp slope. unit: degree. (0, 80]. default: 20
    float ramp_height_m = 2.0f;    ///< height of the ramp's top. unit: meter. > 0. default: 2

    int stair_count = 8;         ///< number of steps. [1, 1000]. default: 8
    float stair_run_m = 0.4f;    ///< depth of a step. unit: meter. > 0. default: 0.4
    float stair_rise_m = 0.15f;  ///< height of a step. unit: meter. > 0. default: 0.15

    int boulder_count = 40;             ///< boulders in the field. [0, 10000]. default: 40
    float boulder_radius_min_m = 0.3f;  ///< smallest boulder radius. unit: meter. > 0. default: 0.3
    float boulder_radius_max_m =
        1.2f;  ///< largest boulder radius. unit: meter. >= min. default: 1.2

    int gap_count = 4;             ///< crevasses across x. [0, 1000]. default: 4
    float gap_width_min_m = 0.3f;  ///< narrowest crevasse. unit: meter. > 0. default: 0.3
    float gap_width_max_m = 1.5f;  ///< widest crevasse. unit: meter. >= min. default: 1.5
    float gap_depth_m = 3.0f;      ///< depth of the crevasses. unit: meter. > 0. default: 3
};

/// Settings of `kind` with the defaults above.
inline TerrainSettings defaultTerrainSettings(TerrainKind kind) {
    TerrainSettings s;
    s.kind = kind;
    return s;
}

/// A boulder: a half-ellipsoid bump added to the ground.
struct Boulder {
    vec2 center_xz{0.0f};   ///< unit: meter
    float radius_m = 1.0f;  ///< footprint radius. unit: meter
    float height_m = 1.0f;  ///< height of the top above the ground under it. unit: meter
};

class Terrain {
public:
    /// Builds the terrain. Errors: "terrain settings: <field> must be ..., got ...".
    static Result<Terrain> generate(const TerrainSettings& settings);

    const TriangleMesh& mesh() const { return mesh_; }
    const TerrainSettings& settings() const { return settings_; }

    /// Exact height (y) of the mesh surface above (x, z), right-continuous at walls (the
    /// upper or far side). Outside the footprint: the nearest edge's height. unit: meter
    float heightAt(float x_m, float z_m) const;
    /// The function the mesh samples (profile + smooth field), defined everywhere.
    float smoothHeightAt(float x_m, float z_m) const;
    /// True when heightAt == smoothHeightAt everywhere (no smooth field).
    bool exact() const { return !has_field_; }
    /// Is (x, z) over the mesh (inside the square footprint)?
    bool contains(float x_m, float z_m) const {
        return std::abs(x_m) <= half_ && std::abs(z_m) <= half_;
    }
    /// The profile knots (x, height) along x, sorted; equal x makes a wall.
    const std::vector<vec2>& profile() const { return knots_; }
    const std::vector<Boulder>& boulders() const { return boulders_; }

private:
    float profileAt(float x, bool right_side) const;
    float fieldAt(float x, float z) const;
    void build();

    TerrainSettings settings_;
    TriangleMesh mesh_;
    std::vector<vec2> knots_;  // profile (x, h)
    std::vector<Boulder> boulders_;
    vec2 noise_offset_{0.0f};         // seeded shift of the noise domain
    float hills_amplitude_m_ = 0.0f;  // 0: no hills
    float hills_x_end_m_ = 1e30f;     // hills fade out over [end - fade, end] (playground)
    float hills_fade_m_ = 0.0f;
    bool has_field_ = false;
    float half_ = 0.0f;
    std::vector<float> xs_;   // grid columns (sorted, equal pairs at walls)
    std::vector<float> zs_;   // grid rows
    std::vector<float> hgt_;  // vertex heights, column-major: hgt_[c * zs_.size() + r]
};

}  // namespace tarsus::world
