#pragma once
// A scene's terrain and obstacles into a recording (tarsus-sim --gltf-terrain): the
// terrain as one static mesh, static obstacles as meshes placed once, moving ones as
// meshes whose node follows the world's transform every recorded frame.

#include "tarsus/core/result.h"
#include "tarsus/gltf/recorder.h"
#include "tarsus/scene/scene.h"

namespace tarsus::gltf {

/// Adds the terrain (the procedural one kept in `world`, or the scene's mesh file read
/// again) and every obstacle. Errors name the mesh file.
Status addSceneGeometry(Recorder& recorder, const scene::SceneDesc& scene,
                        const scene::SceneWorld& world);

/// The mesh of an obstacle shape (box, sphere or capsule) in its local coordinates.
world::TriangleMesh obstacleMesh(const scene::SceneObstacle& obstacle);

}  // namespace tarsus::gltf
