// Procedural terrains.
//
// Design note. A terrain is h(x, z) = profile(x) + field(x, z) on a rectilinear grid.
// The profile is a polyline of knots along x (ramps, stairs, crevasses) whose walls are
// two knots at the same x; the grid gets a column at every knot x, and two columns at a
// wall (left and right heights), so the mesh between them is a vertical quad and the
// profile is reproduced exactly. The field (fBm of glm::simplex for hills, half-
// ellipsoid boulders) is continuous and only sampled at the vertices.
//
// Each grid cell is split along its (x0, z0)-(x1, z1) diagonal; heightAt() interpolates
// on exactly those triangles (in double), so it is the height of the mesh itself. Every
// random choice comes from tarsus::Rng seeded by the settings: the same seed gives the
// same mesh, bit for bit, on every platform.

#include "tarsus/world/terrain.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <glm/gtc/noise.hpp>

#include "tarsus/core/rng.h"

namespace tarsus::world {
namespace {

constexpr std::array<std::string_view, 7> kKindNames = {"flat",     "hills", "ramp",      "stairs",
                                                        "boulders", "gaps",  "playground"};
constexpr float kWallJumpM = 1e-5f;  // smaller profile jumps are not walls. unit: meter

Error settingError(const char* field, const std::string& rule, double got) {
    return Error{std::string("terrain settings: ") + field + " must be " + rule + ", got " +
                 std::to_string(got)};
}

// One validation rule: a finite value in [lo, hi] (lo excluded when open).
bool inRange(double v, double lo, double hi, bool open_lo) {
    return std::isfinite(v) && (open_lo ? v > lo : v >= lo) && v <= hi;
}

Status validate(const TerrainSettings& s) {
    struct Rule {
        const char* name;
        double v, lo, hi;
        bool open_lo;
    };
    const Rule rules[] = {
        {"size_m", s.size_m, 0, 1e5, true},
        {"cells", double(s.cells), 1, 4096, false},
        {"hills_amplitude_m", s.hills_amplitude_m, 0, 1000, false},
        {"hills_wavelength_m", s.hills_wavelength_m, 0, 1e6, true},
        {"hills_octaves", double(s.hills_octaves), 1, 12, false},
        {"ramp_slope_deg", s.ramp_slope_deg, 0, 80, true},
        {"ramp_height_m", s.ramp_height_m, 0, 1e4, true},
        {"stair_count", double(s.stair_count), 1, 1000, false},
        {"stair_run_m", s.stair_run_m, 0, 1e4, true},
        {"stair_rise_m", s.stair_rise_m, 0, 1e4, true},
        {"boulder_count", double(s.boulder_count), 0, 10000, false},
        {"boulder_radius_min_m", s.boulder_radius_min_m, 0, 1e4, true},
        {"boulder_radius_max_m", s.boulder_radius_max_m, s.boulder_radius_min_m, 1e4, false},
        {"gap_count", double(s.gap_count), 0, 1000, false},
        {"gap_width_min_m", s.gap_width_min_m, 0, 1e4, true},
        {"gap_width_max_m", s.gap_width_max_m, s.gap_width_min_m, 1e4, false},
        {"gap_depth_m", s.gap_depth_m, 0, 1e4, true},
    };
    for (const Rule& r : rules)
        if (!inRange(r.v, r.lo, r.hi, r.open_lo))
            return settingError(r.name,
                                std::string(r.open_lo ? "in (" : "in [") + std::to_string(r.lo) +
                                    ", " + std::to_string(r.hi) + "]",
                                r.v);
    if (int(s.kind) > int(TerrainKind::kPlayground))
        return settingError("kind", "a TerrainKind", double(int(s.kind)));
    return {};
}

}  // namespace

std::string_view terrainKindName(TerrainKind kind) {
    const auto i = size_t(kind);
    return i < kKindNames.size() ? kKindNames[i] : std::string_view("unknown");
}

std::optional<TerrainKind> parseTerrainKind(std::string_view name) {
    for (size_t i = 0; i < kKindNames.size(); ++i)
        if (kKindNames[i] == name) return TerrainKind(i);
    return std::nullopt;
}

Result<Terrain> Terrain::generate(const TerrainSettings& s) {
    if (Status st = validate(s); !st) return Error{st.error()};
    Terrain t;
    t.settings_ = s;
    t.half_ = 0.5f * s.size_m;
    Rng rng(s.seed ^ 0x7465727261696eull);  // "terrain"
    t.noise_offset_ =
        vec2(rng.uniform(-100.0f, 100.0f), rng.uniform(-100.0f, 100.0f));  // small: float precision
    const float L = s.size_m, h = t.half_;
    auto ramp = [&](float x0, float height, float slope_deg) {
        const float run = height / std::tan(glm::radians(slope_deg));
        t.knots_.emplace_back(x0, t.knots_.empty() ? 0.0f : t.knots_.back().y);
        t.knots_.emplace_back(x0 + run, t.knots_.back().y + height);
    };
    auto stairs = [&](float x0, int count, float run, float rise) {  // rise < 0 goes down
        float base = t.knots_.empty() ? 0.0f : t.knots_.back().y;
        for (int i = 0; i < count; ++i) {
            const float x = x0 + float(i) * run;
            t.knots_.emplace_back(x, base + float(i) * rise);
            t.knots_.emplace_back(x, base + float(i + 1) * rise);
        }
    };
    auto gaps = [&](float x_lo, float x_hi, int count, float w_min, float w_max, float depth) {
        // Non-overlapping crevasses: each takes a random slot of equal share of the span.
        const float slot = (x_hi - x_lo) / float(std::max(count, 1));
        const float base = t.knots_.empty() ? 0.0f : t.knots_.back().y;
        for (int i = 0; i < count; ++i) {
            const float w = std::min(rng.uniform(w_min, w_max), 0.8f * slot);
            const float a = x_lo + float(i) * slot + rng.uniform(0.1f * slot, 0.9f * slot - w);
            t.knots_.emplace_back(a, base);
            t.knots_.emplace_back(a, base - depth);
            t.knots_.emplace_back(a + w, base - depth);
            t.knots_.emplace_back(a + w, base);
        }
    };
    auto boulders = [&](float x_lo, float x_hi, int count) {
        for (int i = 0; i < count; ++i) {
            Boulder b;
            b.radius_m = rng.uniform(s.boulder_radius_min_m, s.boulder_radius_max_m);
            b.center_xz = vec2(rng.uniform(x_lo, x_hi), rng.uniform(-h, h));
            b.height_m = b.radius_m * rng.uniform(0.4f, 0.9f);
            t.boulders_.push_back(b);
        }
    };

    switch (s.kind) {
        case TerrainKind::kFlat: break;
        case TerrainKind::kHills: t.hills_amplitude_m_ = s.hills_amplitude_m; break;
        case TerrainKind::kRamp: {
            const float run = s.ramp_height_m / std::tan(glm::radians(s.ramp_slope_deg));
            ramp(-0.5f * run, s.ramp_height_m, s.ramp_slope_deg);
            break;
        }
        case TerrainKind::kStairs:
            stairs(-0.5f * float(s.stair_count) * s.stair_run_m, s.stair_count, s.stair_run_m,
                   s.stair_rise_m);
            break;
        case TerrainKind::kBoulders: boulders(-h, h, s.boulder_count); break;
        case TerrainKind::kGaps:
            gaps(-h, h, s.gap_count, s.gap_width_min_m, s.gap_width_max_m, s.gap_depth_m);
            break;
        case TerrainKind::kPlayground: {
            // Along +x: hills fading out, a ramp up to a plateau, stairs down, one
            // crevasse, then a boulder field. Feature sizes follow the footprint.
            t.hills_amplitude_m_ = s.hills_amplitude_m;
            t.hills_x_end_m_ = -0.3f * L;
            t.hills_fade_m_ = 0.1f * L;
            const float top = std::min(s.ramp_height_m, 0.05f * L);
            const float slope =
                std::max(s.ramp_slope_deg, glm::degrees(std::atan(top / (0.12f * L))));
            ramp(-0.25f * L, top, slope);
            const int steps = std::max(1, std::min(s.stair_count, 12));
            stairs(-0.05f * L, steps, std::min(s.stair_run_m * 3.0f, 0.15f * L / float(steps)),
                   -top / float(steps));
            gaps(0.14f * L, 0.24f * L, 1, std::min(s.gap_width_min_m, 0.03f * L),
                 std::min(s.gap_width_max_m, 0.05f * L), s.gap_depth_m);
            boulders(0.3f * L, h, s.boulder_count);
            break;
        }
    }
    t.has_field_ = t.hills_amplitude_m_ > 0.0f || !t.boulders_.empty();
    t.build();
    return t;
}

float Terrain::profileAt(float x, bool right_side) const {
    if (knots_.empty()) return 0.0f;
    if (x < knots_.front().x) return knots_.front().y;
    if (x > knots_.back().x) return knots_.back().y;
    // Knots at exactly x: the first is the left limit, the last the right limit.
    auto lo = std::lower_bound(knots_.begin(), knots_.end(), x,
                               [](const vec2& k, float v) { return k.x < v; });
    auto hi = std::upper_bound(knots_.begin(), knots_.end(), x,
                               [](float v, const vec2& k) { return v < k.x; });
    if (lo != hi) return right_side ? (hi - 1)->y : lo->y;
    const vec2 a = *(lo - 1), b = *lo;
    return float(double(a.y) + (double(x) - a.x) / (double(b.x) - a.x) * (double(b.y) - a.y));
}

float Terrain::fieldAt(float x, float z) const {
    double y = 0.0;
    if (hills_amplitude_m_ > 0.0f) {
        double fade = 1.0;
        if (hills_fade_m_ > 0.0f)
            fade = 1.0 - smoothstep01((x - (hills_x_end_m_ - hills_fade_m_)) / hills_fade_m_);
        if (fade > 0.0) {
            double amp = hills_amplitude_m_, sum = 0.0;
            float freq = 1.0f / settings_.hills_wavelength_m;
            for (int o = 0; o < settings_.hills_octaves; ++o) {
                sum += amp * double(glm::simplex(vec2(x, z) * freq + noise_offset_ * float(o + 1)));
                amp *= 0.5;
                freq *= 2.0f;
            }
            y += fade * sum;
        }
    }
    double bump = 0.0;
    for (const Boulder& b : boulders_) {
        const double dx = double(x) - b.center_xz.x, dz = double(z) - b.center_xz.y;
        const double d2 = (dx * dx + dz * dz) / (double(b.radius_m) * b.radius_m);
        if (d2 < 1.0) bump = std::max(bump, b.height_m * std::sqrt(1.0 - d2));
    }
    return float(y + bump);
}

float Terrain::smoothHeightAt(float x, float z) const { return profileAt(x, true) + fieldAt(x, z); }

void Terrain::build() {
    const int n = settings_.cells;
    const float cell = settings_.size_m / float(n);
    // Columns: the uniform grid plus every knot inside the footprint (two at a wall).
    struct Column {
        float x;
        bool right;  // which side of a wall
    };
    std::vector<float> breaks;
    for (const vec2& k : knots_)
        if (k.x > -half_ && k.x < half_) breaks.push_back(k.x);
    std::sort(breaks.begin(), breaks.end());
    breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
    std::vector<float> xs;
    for (int i = 0; i <= n; ++i) {
        const float x = i == n ? half_ : -half_ + float(i) * cell;
        // Skip uniform columns closer than 1/100 cell to a knot: no sliver triangles.
        auto it = std::lower_bound(breaks.begin(), breaks.end(), x);
        const bool near = (it != breaks.end() && *it - x < 0.01f * cell) ||
                          (it != breaks.begin() && x - *(it - 1) < 0.01f * cell);
        if (!near || i == 0 || i == n) xs.push_back(x);
    }
    const float x_lo = xs.front() + 0.01f * cell, x_hi = xs.back() - 0.01f * cell;
    for (float b : breaks)
        if (b >= x_lo && b <= x_hi) xs.push_back(b);
    std::sort(xs.begin(), xs.end());
    std::vector<Column> cols;
    for (float x : xs) {
        if (std::abs(profileAt(x, false) - profileAt(x, true)) > kWallJumpM)
            cols.push_back({x, false});
        cols.push_back({x, true});
    }

    zs_.resize(size_t(n) + 1);
    for (int j = 0; j <= n; ++j) zs_[size_t(j)] = j == n ? half_ : -half_ + float(j) * cell;
    const size_t nz = zs_.size();
    xs_.clear();
    hgt_.clear();
    mesh_ = TriangleMesh{};
    mesh_.positions.reserve(cols.size() * nz);
    for (const Column& c : cols) {
        xs_.push_back(c.x);
        const float p = profileAt(c.x, c.right);
        for (float z : zs_) {
            const float y = p + fieldAt(c.x, z);
            hgt_.push_back(y);
            mesh_.positions.emplace_back(c.x, y, z);
        }
    }
    mesh_.triangles.reserve((cols.size() - 1) * (nz - 1) * 2);
    for (size_t c = 0; c + 1 < cols.size(); ++c)
        for (size_t r = 0; r + 1 < nz; ++r) {
            const auto v00 = uint32_t(c * nz + r), v01 = v00 + 1;
            const auto v10 = uint32_t((c + 1) * nz + r), v11 = v10 + 1;
            // Counter-clockwise seen from +y; the shared diagonal is v00-v11.
            mesh_.triangles.push_back({v00, v11, v10});
            mesh_.triangles.push_back({v00, v01, v11});
        }
    mesh_.computeNormals();
}

float Terrain::heightAt(float x_m, float z_m) const {
    const double x = std::clamp(x_m, -half_, half_), z = std::clamp(z_m, -half_, half_);
    // Cell columns c0 < c1 with xs[c0] <= x < xs[c1]; walls (equal xs) are skipped, and
    // x on a wall picks the cell right of it (the right-side column).
    size_t c1 = size_t(std::upper_bound(xs_.begin(), xs_.end(), float(x)) - xs_.begin());
    c1 = std::clamp<size_t>(c1, 1, xs_.size() - 1);
    size_t c0 = c1 - 1;
    while (c0 > 0 && xs_[c0] == xs_[c1]) --c0;  // only at the far edge after clamping
    size_t r1 = size_t(std::upper_bound(zs_.begin(), zs_.end(), float(z)) - zs_.begin());
    r1 = std::clamp<size_t>(r1, 1, zs_.size() - 1);
    const size_t r0 = r1 - 1, nz = zs_.size();
    const double u = (x - xs_[c0]) / (double(xs_[c1]) - xs_[c0]);
    const double v = (z - zs_[r0]) / (double(zs_[r1]) - zs_[r0]);
    const double h00 = hgt_[c0 * nz + r0], h01 = hgt_[c0 * nz + r1];
    const double h10 = hgt_[c1 * nz + r0], h11 = hgt_[c1 * nz + r1];
    if (u >= v) return float(h00 + u * (h10 - h00) + v * (h11 - h10));
    return float(h00 + v * (h01 - h00) + u * (h11 - h01));
}

}  // namespace tarsus::world
