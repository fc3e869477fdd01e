#pragma once
// Internal. The template of a creature written with tarsus's own skeleton and solids
// (see recorder.h for the names and the hierarchy).

#include <memory>
#include <string>

#include "recording.h"
#include "tarsus/locomotion/morphology.h"

namespace tarsus::gltf {

std::shared_ptr<const CreatureTemplate> makeNativeTemplate(const loco::CreatureDesc& desc);

/// A glTF material from a creature colour (0xAABBGGRR, sRGB): linear baseColorFactor.
int addColorMaterial(GlbBuilder& b, const std::string& name, uint32_t rgba);

/// Mesh bones become the corrected frames: each frame turned (shortest arc) so that its
/// +Y points exactly at the next joint, its twist kept.
void alignFrames(std::span<const vec3> joints, std::span<const quat> frames, std::span<quat> out);

}  // namespace tarsus::gltf
