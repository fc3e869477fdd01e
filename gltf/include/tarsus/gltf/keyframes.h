#pragma once
// Keyframe reduction for glTF LINEAR channels: which samples of a channel can be dropped
// so that interpolating the keys that are kept (lerp for vectors, slerp for rotations,
// as glTF players do) stays within a tolerance of every sample.
//
// The greedy pass keeps the first sample, then extends each span as far as the samples
// inside it stay within tolerance (searched by doubling, then bisection, so that a long
// still channel costs O(n log n) checks, not O(n²)), and keeps its end. Every span is
// verified against every sample it covers: the guarantee holds at the sample times.

#include <cstdint>
#include <span>
#include <vector>

#include "tarsus/core/math.h"

namespace tarsus::gltf {

/// Indices of the samples to keep (increasing; first and last always kept). `times_s`
/// strictly increasing, same size as `values`. Every dropped sample lies within
/// `tolerance_m` (>= 0; unit: meter) of the lerp of its neighbouring kept keys.
std::vector<uint32_t> reduceVec3Keys(std::span<const float> times_s, std::span<const vec3> values,
                                     float tolerance_m);

/// The same for rotations: every dropped sample is within `tolerance_rad` (>= 0; unit:
/// radian, the angle of the rotation between them) of the slerp of its kept neighbours.
/// `values` must be sign-continuous (dot of neighbours >= 0), as glTF expects.
std::vector<uint32_t> reduceQuatKeys(std::span<const float> times_s, std::span<const quat> values,
                                     float tolerance_rad);

/// Rotation angle between two unit quaternions (q and -q are the same rotation), in
/// [0, pi]. unit: radian
float quatAngle(const quat& a, const quat& b);

}  // namespace tarsus::gltf
