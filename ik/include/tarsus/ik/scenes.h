#pragma once
// Reference models shared by the tests, tarsus-ik-bench and demos: Buss & Kim's trees
// and a spider leg. Owning containers with views over them (set-up code, not per frame).

#include <vector>

#include "tarsus/ik/chain.h"
#include "tarsus/ik/tree.h"

namespace tarsus::ik {

/// A tree that owns its arrays.
struct TreeModel {
    std::vector<vec3> joints_ws;   ///< rest pose. unit: meter
    std::vector<int32_t> parents;  ///< parents[0] = -1, parents first
    std::vector<float> lengths_m;  ///< lengths_m[k]: bone parents[k] → k. unit: meter
    std::vector<int32_t> effectors;

    TreeView view() { return {joints_ws, parents, lengths_m, effectors}; }
};

/// Buss & Kim's "Y": a trunk of 3 bones then two arms of 2 bones (7 bones, 2 effectors),
/// 1 m tall, in the XY plane, root at the origin.
TreeModel buildYTree();

/// Buss & Kim's "double Y": a trunk that splits twice (14 bones, 4 effectors).
TreeModel buildDoubleYTree();

/// A chain that owns its arrays.
struct ChainModel {
    std::vector<vec3> joints_ws;               ///< unit: meter
    std::vector<float> lengths_m;              ///< unit: meter
    std::vector<JointConstraint> constraints;  ///< empty or one per bone
    std::vector<quat> frames_ws;               ///< one per bone
    quat root_frame_ws{1, 0, 0, 0};
    vec3 pole_ws{0, 0, 0};
    bool use_pole = false;

    ChainView view() {
        ChainView v;
        v.joints_ws = joints_ws;
        v.lengths_m = lengths_m;
        v.constraints = constraints;
        v.frames_ws = frames_ws;
        v.root_frame_ws = root_frame_ws;
        v.pole_ws = pole_ws;
        v.use_pole = use_pole;
        return v;
    }
};

/// A straight chain of `bones` bones of `length_m` each along +Y from the origin,
/// frames from +X up, unconstrained.
ChainModel buildStraightChain(size_t bones, float length_m);

/// A spider leg: coxa-femur (a cone about its rest direction, free twist), then two
/// hinge knees about the leg's lateral axis bending down; hip at the origin, leg out
/// along +X, knee up, pole above the knee. With `constrained` false the limits are
/// dropped (frames kept).
ChainModel buildSpiderLeg(bool constrained);

}  // namespace tarsus::ik
