#pragma once
// CeilingGrid: a conservative broad phase for clearance queries against a world's static
// geometry. Over a regular grid of square cells in the x-z plane it keeps, per cell, an
// upper bound of the y any static surface reaches above that cell. An axis-aligned box whose
// bottom lies above the bound of every cell under it holds no static surface: a capsule
// test inside it needs no ray. The bound is only ever raised, so it stays an upper bound as
// static geometry is added; the grid is rebuilt when the terrain is replaced.
//
// A triangle raises the cells its x-z bounds overlap by the highest point of its plane over
// each cell (a linear function's maximum over a rectangle is at a corner), capped by its
// highest vertex: flat and gently sloped ground keeps tight bounds at any triangle size.
// A second level keeps the largest bound of each block of 8 x 8 cells, for large boxes.
// Geometry outside the grid's extent (obstacles beyond the terrain) is kept as boxes and
// tested one by one; beyond kMaxOutside of them, or past kMaxWork cell updates, the grid
// answers "not clear" everywhere (the rays then decide, as without it).

#include <cstdint>
#include <span>
#include <vector>

#include "tarsus/core/math.h"

namespace tarsus::world {

class CeilingGrid {
public:
    /// At most this many cells (4 bytes each); larger extents get larger cells.
    static constexpr size_t kMaxCells = size_t(1) << 20;
    /// Cells are at least this wide. unit: meter
    static constexpr float kMinCell_m = 0.02f;
    /// Boxes kept outside the extent before the grid gives up.
    static constexpr size_t kMaxOutside = 64;
    /// Cell updates over all the geometry added before the grid gives up (many large
    /// overlapping triangles would otherwise take time quadratic in their size).
    static constexpr size_t kMaxWork = 32 * kMaxCells;

    /// Empties the grid and sizes it to cover the x-z bounds of `positions` (world space).
    void reset(std::span<const vec3> positions);
    /// Raises the cells under a triangle (world space).
    void addTriangle(const vec3& a, const vec3& b, const vec3& c);
    /// Raises the cells under a box (world space; the box's top is its bound).
    void addBox(const vec3& lo, const vec3& hi);
    /// True when no surface added lies inside the box [lo, hi] (lo <= hi componentwise).
    bool boxClear(const vec3& lo, const vec3& hi) const;

    size_t cellCount() const { return top_.size(); }
    float cellSize() const { return cell_m_; }

private:
    bool spend(int i0, int i1, int k0, int k1);
    void raise(int i0, int i1, int k0, int k1, float y);
    void raiseCoarse(int i0, int i1, int k0, int k1, float y);

    float x0_ = 0.0f, z0_ = 0.0f, cell_m_ = 1.0f, inv_cell_ = 1.0f;
    int nx_ = 0, nz_ = 0;
    std::vector<float> top_;  // nx_ * nz_, row-major in z; -inf: nothing above
    int cx_ = 0, cz_ = 0;
    std::vector<float> coarse_;  // cx_ * cz_: the largest of each block of 8 x 8 cells
    std::vector<vec3> outside_lo_, outside_hi_;
    size_t work_ = 0;
    bool gave_up_ = false;
};

}  // namespace tarsus::world
