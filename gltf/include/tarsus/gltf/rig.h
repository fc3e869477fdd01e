#pragma once
// Driving a user's own rigged model (IK-Rig-style retargeting).
//
// A rig is a glTF 2.0 file (.glb or .gltf) with a skinned mesh. A rig map (JSON, see
// docs/gltf.md) names its body bone and, per leg, the bones tarsus drives, hip first;
// autoMapRig() finds them from the hierarchy and the bone names instead, and reports
// what it matched. RigBinding::bind() then derives a normal loco::CreatureDesc from the
// bind pose (hip positions, segment lengths, rest feet, bend hints, hinge axes, radii from
// the skinned vertices), which a Crowd walks like any creature file, and keeps per bone
// the rest-rotation offset between tarsus's chain frame (+Y along the bone, ik
// conventions) and the rig's bone, whatever axis its bones point along. The recorder
// (recorder.h, Recorder::bindRig) then writes the rig's own nodes, meshes, materials and
// skins, with each driven bone's rotation (and the body's translation) per frame:
//   rig bone world rotation = tarsus frame * offset,  local = conj(parent world) * world.
// Bones between two driven ones (twist bones, helpers) and bones off the chains keep
// their rest local transform, so they follow their parent rigidly; the joints of a
// chain land exactly on tarsus's joints, since the derived segment lengths are the
// rig's own.
//
// Every error is one line naming the file and the bone, e.g.
//   spider.map.json: legs[2].bones[1]: 'tibia_L2' is not below 'femur_L2' in spider.glb

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tarsus/core/math.h"
#include "tarsus/core/result.h"
#include "tarsus/locomotion/morphology.h"

namespace tarsus::gltf {

/// One leg of a rig map.
struct RigLegMap {
    /// The tarsus leg name (e.g. "L2"); empty: R or L (from the side of the hip) and a
    /// number counted from the front.
    std::string name;
    /// The bones tarsus drives, hip first, 2 to 6; each below the one before in the
    /// hierarchy (other bones may lie between: they follow their parent).
    std::vector<std::string> bones;
    /// The node at the foot's tip (where the foot touches the ground). Empty: the last
    /// bone's only child, or else the far end of the vertices skinned to the last bone.
    std::string foot;
};

struct RigMap {
    std::string name;             ///< creature name; empty: the rig file's stem
    std::string body;             ///< the body bone: tarsus's body (one segment)
    std::vector<RigLegMap> legs;  ///< at least one
    /// The rig's up and front in its scene space (glTF: +Y up, the front faces +Z).
    /// Unit vectors, not parallel. default +Y, +Z
    vec3 up{0.0f, 1.0f, 0.0f};
    vec3 forward{0.0f, 0.0f, 1.0f};
    /// Body height above flat ground when standing; 0: from the bind pose (the mean
    /// depth of the feet below the body bone). unit: meter; >= 0. default 0
    float standing_height_m = 0.0f;
    /// Hinge limits about the rest pose, +- this. unit: degree; (0, 180]. default 80
    float hinge_range_deg = 80.0f;
    /// Default gait name; empty: "tripod" (tetrapod for 4 legs, wave for fewer).
    std::string gait;
    /// Top speed; 0: 1.35 leg reaches per second. unit: m/s; >= 0. default 0
    float max_speed_mps = 0.0f;
};

/// A skinned glTF model, read-only once loaded.
class Rig {
public:
    /// Loads a .glb or .gltf (at most 1 GiB). Errors: not glTF, no skin, non-finite or
    /// degenerate node transforms (naming the node), bad skin data.
    static Result<Rig> load(const std::string& path);

    const std::string& path() const;
    size_t nodeCount() const;
    const std::string& nodeName(size_t node) const;
    int parent(size_t node) const;  ///< -1 for a root
    std::optional<size_t> findNode(std::string_view name) const;
    bool isJoint(size_t node) const;  ///< a joint of some skin
    /// Node position in the scene at rest (the nodes' own transforms). unit: meter
    vec3 restPosition(size_t node) const;

    struct Data;
    const Data& data() const { return *d_; }

private:
    friend class RigBinding;
    std::shared_ptr<const Data> d_;
};

/// Parses a rig map (JSON text). Errors name `label` and the JSON path.
Result<RigMap> parseRigMap(std::string_view json_text, const std::string& label);
Result<RigMap> loadRigMap(const std::string& path);
/// The map as JSON (the file format parseRigMap reads), e.g. to save an auto-map.
std::string rigMapToJson(const RigMap& map);

/// Finds the body and the legs from the hierarchy and the names: the body is the
/// topmost joint named like a body (body, pelvis, hips, root, torso, thorax, spine,
/// cephalothorax) with two legs or more below it, else the joint most leg chains hang
/// from; a leg is a chain of joints from the body down to a tip below it (bones named
/// twist, roll or helper are skipped: they follow their parent; a last joint with no
/// skinned vertices is the foot's tip); branches named like a head, tail, abdomen, neck,
/// jaw or antenna are not legs. The front is toward the head (or away from the tail)
/// when there is one, else +Z; up is +Y. `report` (optional) gets one line per finding.
Result<RigMap> autoMapRig(const Rig& rig, std::vector<std::string>* report = nullptr);

class RigBinding {
public:
    /// Checks the map against the rig and derives the creature. `map_label` names the
    /// map in messages (its file, or "auto-map").
    static Result<std::shared_ptr<const RigBinding>> bind(const Rig& rig, const RigMap& map,
                                                          const std::string& map_label);

    /// The derived creature; passes loco::validateCreature.
    const loco::CreatureDesc& creature() const;
    /// What the derivation chose, one line each (standing height, pulled-in feet...).
    const std::vector<std::string>& notes() const;

    struct Data;
    const Data& data() const { return *d_; }

private:
    std::shared_ptr<const Data> d_;
};

}  // namespace tarsus::gltf
