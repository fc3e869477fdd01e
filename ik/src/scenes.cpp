#include "tarsus/ik/scenes.h"

namespace tarsus::ik {

namespace {

int32_t add(TreeModel& t, int32_t parent, const vec3& offset) {
    const vec3 base = parent < 0 ? vec3(0) : t.joints_ws[size_t(parent)];
    t.joints_ws.push_back(base + offset);
    t.parents.push_back(parent);
    t.lengths_m.push_back(parent < 0 ? 0.0f : glm::length(offset));
    return int32_t(t.joints_ws.size() - 1);
}

int32_t addArm(TreeModel& t, int32_t from, const vec3& dir, int bones, float length_m) {
    int32_t k = from;
    for (int i = 0; i < bones; ++i) k = add(t, k, glm::normalize(dir) * length_m);
    return k;
}

}  // namespace

TreeModel buildYTree() {
    TreeModel t;
    const int32_t root = add(t, -1, vec3(0));
    const int32_t base = addArm(t, root, vec3(0, 1, 0), 3, 0.2f);
    t.effectors.push_back(addArm(t, base, vec3(-1, 1, 0), 2, 0.2f));
    t.effectors.push_back(addArm(t, base, vec3(1, 1, 0), 2, 0.2f));
    return t;
}

TreeModel buildDoubleYTree() {
    TreeModel t;
    const int32_t root = add(t, -1, vec3(0));
    const int32_t base = addArm(t, root, vec3(0, 1, 0), 2, 0.2f);
    for (float side : {-1.0f, 1.0f}) {
        const int32_t sub = addArm(t, base, vec3(side, 1, 0), 2, 0.2f);
        t.effectors.push_back(addArm(t, sub, vec3(side - 0.5f, 1, 0), 2, 0.15f));
        t.effectors.push_back(addArm(t, sub, vec3(side + 0.5f, 1, 0), 2, 0.15f));
    }
    return t;
}

ChainModel buildStraightChain(size_t bones, float length_m) {
    ChainModel c;
    c.lengths_m.assign(bones, length_m);
    c.joints_ws.resize(bones + 1);
    for (size_t i = 0; i <= bones; ++i) c.joints_ws[i] = vec3(0, float(i) * length_m, 0);
    c.frames_ws.resize(bones);
    initFrames(c.joints_ws, c.root_frame_ws, vec3(1, 0, 0), c.frames_ws);
    return c;
}

ChainModel buildSpiderLeg(bool constrained) {
    ChainModel c;
    // Hip at the origin; femur up and out, tibia down, tarsus down to the ground.
    c.joints_ws = {vec3(0, 0, 0), vec3(0.08f, 0.06f, 0), vec3(0.22f, 0.1f, 0),
                   vec3(0.3f, -0.12f, 0)};
    c.lengths_m.resize(3);
    for (size_t i = 0; i < 3; ++i)
        c.lengths_m[i] = glm::distance(c.joints_ws[i], c.joints_ws[i + 1]);
    c.frames_ws.resize(3);
    // Frames: +X up-ish (the bone's "up"), so Z = X × Y is the lateral hinge axis.
    initFrames(c.joints_ws, c.root_frame_ws, vec3(0, 1, 0), c.frames_ws);
    c.pole_ws = vec3(0.15f, 0.4f, 0.0f);
    c.use_pole = true;
    if (constrained) {
        // Knee angles of the rest pose, so that the limits are set around it.
        std::vector<quat> local(3);
        localRotations(c.frames_ws, c.root_frame_ws, local);
        const vec3 rest_dir = c.frames_ws[0] * kBoneAxis_ls;
        c.constraints.push_back(JointConstraint::cone(rest_dir, 1.0f));
        for (size_t i = 1; i < 3; ++i) {
            const float a = signedAngle(kBoneAxis_ls, local[i] * kBoneAxis_ls, vec3(0, 0, 1));
            c.constraints.push_back(
                JointConstraint::hinge(vec3(0, 0, 1), vec3(0, 1, 0), a - 1.2f, a + 1.0f));
        }
    }
    return c;
}

}  // namespace tarsus::ik
