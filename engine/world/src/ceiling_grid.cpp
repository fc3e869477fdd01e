#include "ceiling_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tarsus::world {
namespace {

constexpr float kNothing = -std::numeric_limits<float>::infinity();
// A query visits at most this many cells of a level: a box too large for the fine cells is
// answered by the coarse ones (kBlock x kBlock fine cells each), one too large for those is
// left to the rays.
constexpr int kMaxQueryCells = 256;
constexpr int kBlock = 8;

bool finite3(const vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

void CeilingGrid::reset(std::span<const vec3> positions) {
    top_.clear();
    coarse_.clear();
    cx_ = cz_ = 0;
    outside_lo_.clear();
    outside_hi_.clear();
    gave_up_ = false;
    work_ = 0;
    nx_ = nz_ = 0;
    float xmin = std::numeric_limits<float>::max(), zmin = xmin;
    float xmax = -xmin, zmax = -xmin;
    for (const vec3& p : positions) {
        if (!finite3(p)) continue;
        xmin = std::min(xmin, p.x);
        xmax = std::max(xmax, p.x);
        zmin = std::min(zmin, p.z);
        zmax = std::max(zmax, p.z);
    }
    if (!(xmin <= xmax && zmin <= zmax)) return;
    const double w = std::max(double(xmax) - xmin, 1e-3), d = std::max(double(zmax) - zmin, 1e-3);
    double cell = std::max(double(kMinCell_m), std::sqrt(w * d / double(kMaxCells)));
    // The cell count rounds up per axis: grow the cell until both fit.
    for (;;) {
        const double nx = std::floor(w / cell) + 1.0, nz = std::floor(d / cell) + 1.0;
        if (nx * nz <= double(kMaxCells)) {
            nx_ = int(nx);
            nz_ = int(nz);
            break;
        }
        cell *= 1.01;
    }
    cell_m_ = float(cell);
    inv_cell_ = float(1.0 / cell);
    x0_ = xmin;
    z0_ = zmin;
    top_.assign(size_t(nx_) * size_t(nz_), kNothing);
    cx_ = (nx_ + kBlock - 1) / kBlock;
    cz_ = (nz_ + kBlock - 1) / kBlock;
    coarse_.assign(size_t(cx_) * size_t(cz_), kNothing);
}

bool CeilingGrid::spend(int i0, int i1, int k0, int k1) {
    const size_t cells = size_t(i1 - i0 + 1) * size_t(k1 - k0 + 1);
    if (work_ + cells > kMaxWork) {
        gave_up_ = true;
        return false;
    }
    work_ += cells;
    return true;
}

void CeilingGrid::raise(int i0, int i1, int k0, int k1, float y) {
    if (!spend(i0, i1, k0, k1)) return;
    for (int k = k0; k <= k1; ++k) {
        float* row = top_.data() + size_t(k) * size_t(nx_);
        for (int i = i0; i <= i1; ++i) row[i] = std::max(row[i], y);
    }
    raiseCoarse(i0, i1, k0, k1, y);
}

void CeilingGrid::raiseCoarse(int i0, int i1, int k0, int k1, float y) {
    for (int k = k0 / kBlock; k <= k1 / kBlock; ++k) {
        float* row = coarse_.data() + size_t(k) * size_t(cx_);
        for (int i = i0 / kBlock; i <= i1 / kBlock; ++i) row[i] = std::max(row[i], y);
    }
}

void CeilingGrid::addBox(const vec3& lo, const vec3& hi) {
    if (gave_up_) return;
    if (!finite3(lo) || !finite3(hi)) {
        gave_up_ = true;
        return;
    }
    const float fi0 = std::floor((lo.x - x0_) * inv_cell_),
                fi1 = std::floor((hi.x - x0_) * inv_cell_);
    const float fk0 = std::floor((lo.z - z0_) * inv_cell_),
                fk1 = std::floor((hi.z - z0_) * inv_cell_);
    if (nx_ == 0 || fi0 < 0.0f || fk0 < 0.0f || fi1 >= float(nx_) || fk1 >= float(nz_)) {
        if (outside_lo_.size() >= kMaxOutside) {
            gave_up_ = true;
            return;
        }
        outside_lo_.push_back(lo);
        outside_hi_.push_back(hi);
        return;
    }
    raise(int(fi0), int(fi1), int(fk0), int(fk1), hi.y);
}

void CeilingGrid::addTriangle(const vec3& a, const vec3& b, const vec3& c) {
    if (gave_up_) return;
    const vec3 lo = glm::min(a, glm::min(b, c)), hi = glm::max(a, glm::max(b, c));
    if (!finite3(lo) || !finite3(hi)) return;  // such a triangle is never hit
    const float fi0 = std::floor((lo.x - x0_) * inv_cell_),
                fi1 = std::floor((hi.x - x0_) * inv_cell_);
    const float fk0 = std::floor((lo.z - z0_) * inv_cell_),
                fk1 = std::floor((hi.z - z0_) * inv_cell_);
    if (nx_ == 0 || fi0 < 0.0f || fk0 < 0.0f || fi1 >= float(nx_) || fk1 >= float(nz_)) {
        addBox(lo, hi);
        return;
    }
    const int i0 = int(fi0), i1 = int(fi1), k0 = int(fk0), k1 = int(fk1);
    if (i0 == i1 && k0 == k1) {
        raise(i0, i1, k0, k1, hi.y);
        return;
    }
    // The plane in double, from the corners as given (Embree's triangle): a float cross
    // product of nearly parallel edges points far off the plane.
    const glm::dvec3 da(a), e1 = glm::dvec3(b) - da, e2 = glm::dvec3(c) - da;
    const glm::dvec3 n = glm::cross(e1, e2);
    const double n_len = glm::length(n);
    const double longest2 =
        std::max({glm::dot(e1, e1), glm::dot(e2, e2), glm::dot(e2 - e1, e2 - e1)});
    // Steeper than 100:1, or a sliver (its edges within about a twentieth of a degree of
    // each other): its top everywhere under it.
    if (!(std::abs(n.y) > 0.01 * n_len) || !(n_len > 1e-3 * longest2)) {
        raise(i0, i1, k0, k1, hi.y);
        return;
    }
    if (!spend(i0, i1, k0, k1)) return;
    const double gx = -n.x / n.y, gz = -n.z / n.y;
    // Each cell's rectangle is padded by a hundredth of a cell, so that a point the cell
    // index puts in it lies inside despite the rounding of the cell's edges.
    const double pad = 0.01 * double(cell_m_);
    for (int k = k0; k <= k1; ++k) {
        const double rz0 = std::max(double(lo.z), double(z0_) + k * double(cell_m_) - pad) - da.z;
        const double rz1 =
            std::min(double(hi.z), double(z0_) + (k + 1) * double(cell_m_) + pad) - da.z;
        const double dz = std::max(gz * rz0, gz * rz1);
        float* row = top_.data() + size_t(k) * size_t(nx_);
        for (int i = i0; i <= i1; ++i) {
            const double rx0 =
                std::max(double(lo.x), double(x0_) + i * double(cell_m_) - pad) - da.x;
            const double rx1 =
                std::min(double(hi.x), double(x0_) + (i + 1) * double(cell_m_) + pad) - da.x;
            const float y = std::min(hi.y, float(da.y + std::max(gx * rx0, gx * rx1) + dz));
            row[i] = std::max(row[i], y);
            float& block = coarse_[size_t(k / kBlock) * size_t(cx_) + size_t(i / kBlock)];
            block = std::max(block, y);
        }
    }
}

bool CeilingGrid::boxClear(const vec3& lo, const vec3& hi) const {
    if (gave_up_ || !finite3(lo) || !finite3(hi)) return false;
    for (size_t j = 0; j < outside_lo_.size(); ++j)
        if (glm::all(glm::lessThanEqual(outside_lo_[j], hi)) &&
            glm::all(glm::lessThanEqual(lo, outside_hi_[j])))
            return false;
    if (nx_ == 0) return true;
    // The bounds were rounded to float on the way (plane evaluations, cell edges): a surface
    // within this of the box's bottom counts as reaching it.
    const float floor_y = lo.y - (1e-4f + 1e-6f * std::abs(lo.y));
    // Cell indices clamped to [-1, n], then floored by truncation and a correction for
    // negative fractions (std::floor is a call without SSE4.1; t + 1 truncated is not a
    // floor, as t + 1 rounds up when t lies just below a power of two).
    const auto cell = [](float t, int n) {
        t = std::clamp(t, -1.0f, float(n));
        const int i = int(t);
        return i - int(t < float(i));
    };
    const int i0 = cell((lo.x - x0_) * inv_cell_, nx_), i1 = cell((hi.x - x0_) * inv_cell_, nx_);
    const int k0 = cell((lo.z - z0_) * inv_cell_, nz_), k1 = cell((hi.z - z0_) * inv_cell_, nz_);
    // Cells beyond the extent hold nothing (what lies there is in the outside boxes).
    int a0 = std::max(i0, 0), a1 = std::min(i1, nx_ - 1);
    int b0 = std::max(k0, 0), b1 = std::min(k1, nz_ - 1);
    if (a0 > a1 || b0 > b1) return true;
    const float* cells = top_.data();
    int stride = nx_;
    if ((a1 - a0 + 1) * (b1 - b0 + 1) > kMaxQueryCells) {
        a0 /= kBlock, a1 /= kBlock, b0 /= kBlock, b1 /= kBlock;
        if ((a1 - a0 + 1) * (b1 - b0 + 1) > kMaxQueryCells) return false;
        cells = coarse_.data();
        stride = cx_;
    }
    for (int k = b0; k <= b1; ++k) {
        const float* row = cells + size_t(k) * size_t(stride);
        for (int i = a0; i <= a1; ++i)
            if (row[i] >= floor_y) return false;
    }
    return true;
}

}  // namespace tarsus::world
