#pragma once
// Internal. The template of a creature written with a rig's own nodes and meshes.

#include <memory>

#include "recording.h"

namespace tarsus::gltf {

class RigBinding;
std::shared_ptr<const CreatureTemplate> makeRigTemplate(std::shared_ptr<const RigBinding> rig);

}  // namespace tarsus::gltf
