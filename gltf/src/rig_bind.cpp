// Deriving a creature from a rig's bind pose, and the rest-rotation offsets that map
// tarsus's chain frames onto the rig's bones (see rig.h).
//
// The body frame sits at the body bone's head with the map's up and forward. Per leg:
// the hip is the first bone's head; segment k runs from bone k's head to bone k+1's (the
// last to the foot's tip), so the rig's bones and tarsus's segments have the same
// lengths; the rest foot is the tip moved to the standing height; the bend hint points
// from the hip-foot line toward the knees; the first joint is a cone (it swings the leg
// plane), the others hinges about the axis the rig's rest pose bends them around, +- the
// map's range; radii come from the skinned vertices around each bone, the body part from
// those of the body bone.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "rig_data.h"
#include "tarsus/ik/chain.h"
#include "tarsus/locomotion/leg_ik.h"

namespace tarsus::gltf {

const loco::CreatureDesc& RigBinding::creature() const { return d_->creature; }
const std::vector<std::string>& RigBinding::notes() const { return d_->notes; }

namespace {

std::string fmt(float v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", double(v));
    return b;
}

bool isBelow(const Rig::Data& d, int node, int ancestor) {
    for (int a = d.nodes[size_t(node)].parent; a >= 0; a = d.nodes[size_t(a)].parent)
        if (a == ancestor) return true;
    return false;
}

// Distance from p to segment a-b. unit: meter
float segmentDistance(const vec3& p, const vec3& a, const vec3& b) {
    const vec3 ab = b - a;
    const float t =
        std::clamp(glm::dot(p - a, ab) / std::max(glm::dot(ab, ab), 1e-20f), 0.0f, 1.0f);
    return glm::length(p - (a + ab * t));
}

}  // namespace

Result<std::shared_ptr<const RigBinding>> RigBinding::bind(const Rig& rig, const RigMap& map,
                                                           const std::string& label) {
    const Rig::Data& rd = rig.data();
    auto d = std::make_shared<Data>();
    const std::string& model = rd.label;
    auto fail = [&](const std::string& path, const std::string& what) {
        return Error{label + ": " + path + ": " + what};
    };
    auto node = [&](const std::string& path, const std::string& name) -> Result<int> {
        const auto n = rig.findNode(name);
        if (!n) return fail(path, "no node '" + name + "' in " + model);
        return int(*n);
    };
    auto pos = [&](int n) { return vec3(rd.rest_world[size_t(n)][3]); };
    auto rot = [&](const std::string& path, int n, quat& r, float& s) -> Status {
        if (!rotationScale(rd.rest_world[size_t(n)], r, s))
            return fail(path, "bone '" + rd.nodes[size_t(n)].name +
                                  "' has a non-uniform or degenerate scale at rest in " + model);
        return {};
    };

    auto body = node("body", map.body);
    if (!body) return Error{body.error()};
    d->body = *body;
    quat body_rot;
    float body_scale;
    if (Status st = rot("body", d->body, body_rot, body_scale); !st) return Error{st.error()};

    // Body frame: x right, y up, z forward (right-handed), at the body bone's head.
    const vec3 up = glm::normalize(map.up);
    const vec3 fwd = safeNormalize(projectOnPlane(map.forward, up), anyPerpendicular(up));
    const quat qb = glm::normalize(glm::quat_cast(mat3(glm::cross(up, fwd), up, fwd)));
    const vec3 pb = pos(d->body);
    const quat to_bs = glm::conjugate(qb);
    d->body_offset = glm::normalize(to_bs * body_rot);

    loco::CreatureDesc& c = d->creature;
    c.name = !map.name.empty() ? map.name : std::filesystem::path(rig.path()).stem().string();
    if (c.name.empty()) c.name = "rig";
    std::set<int> used = {d->body};
    struct LegGeom {
        std::vector<vec3> joints_ws;  // heads, then the tip
    };
    std::vector<LegGeom> geom;
    std::vector<uint8_t> driven(rd.nodes.size(), 0);
    driven[size_t(d->body)] = 1;
    for (size_t i = 0; i < map.legs.size(); ++i) {
        const RigLegMap& lm = map.legs[i];
        const std::string lp = "legs[" + std::to_string(i) + "]";
        if (lm.bones.size() < 2 || lm.bones.size() > 6)
            return fail(lp + ".bones",
                        std::to_string(lm.bones.size()) + " bones: a leg has 2 to 6");
        Data::Leg leg;
        LegGeom g;
        for (size_t k = 0; k < lm.bones.size(); ++k) {
            const std::string bp = lp + ".bones[" + std::to_string(k) + "]";
            auto n = node(bp, lm.bones[k]);
            if (!n) return Error{n.error()};
            if (!used.insert(*n).second)
                return fail(bp, "bone '" + lm.bones[k] + "' is mapped twice (or is the body)");
            if (!rd.joint[size_t(*n)])
                return fail(bp, "'" + lm.bones[k] + "' is not a joint of any skin in " + model);
            const int above = k == 0 ? d->body : leg.bones.back();
            if (!isBelow(rd, *n, above))
                return fail(bp, "'" + lm.bones[k] + "' is not below '" +
                                    rd.nodes[size_t(above)].name + "' in " + model);
            quat r;
            float s;
            if (Status st = rot(bp, *n, r, s); !st) return Error{st.error()};
            leg.bones.push_back(*n);
            g.joints_ws.push_back(pos(*n));
            driven[size_t(*n)] = 1;
        }
        // The foot's tip.
        const int last = leg.bones.back();
        if (!lm.foot.empty()) {
            auto f = node(lp + ".foot", lm.foot);
            if (!f) return Error{f.error()};
            if (!isBelow(rd, *f, last))
                return fail(lp + ".foot", "'" + lm.foot + "' is not below '" +
                                              rd.nodes[size_t(last)].name + "' in " + model);
            g.joints_ws.push_back(pos(*f));
        } else {
            std::vector<int> kids;
            for (size_t n = 0; n < rd.nodes.size(); ++n)
                if (rd.nodes[n].parent == last) kids.push_back(int(n));
            if (kids.size() == 1) {
                g.joints_ws.push_back(pos(kids[0]));
            } else {
                // The far end of the vertices skinned to the last bone, along it.
                const vec3 a = g.joints_ws.back();
                const vec3 dir = safeNormalize(a - g.joints_ws[g.joints_ws.size() - 2], up);
                float far = 0.0f;
                for (const auto& v : rd.vertices)
                    if (v.node == last) far = std::max(far, glm::dot(v.p_ws - a, dir));
                if (!(far > 0.0f))
                    return fail(lp + ".foot",
                                "bone '" + rd.nodes[size_t(last)].name +
                                    "' has no child and no skinned vertices to end the "
                                    "leg; name the foot's tip node");
                g.joints_ws.push_back(a + dir * far);
                d->notes.push_back(lp + ": the foot's tip is the far end of '" +
                                   rd.nodes[size_t(last)].name + "''s vertices");
            }
        }
        for (size_t k = 0; k + 1 < g.joints_ws.size(); ++k)
            if (!(glm::length(g.joints_ws[k + 1] - g.joints_ws[k]) > 1e-6f))
                return fail(lp, "bone '" + rd.nodes[size_t(leg.bones[k])].name +
                                    "' has zero length (its head and the next joint coincide)");
        d->legs.push_back(std::move(leg));
        geom.push_back(std::move(g));
    }
    if (map.legs.empty()) return fail("legs", "no legs");

    // Standing height: the mean depth of the feet below the body's head.
    float mean_reach = 0.0f, depth = 0.0f;
    for (const LegGeom& g : geom) {
        for (size_t k = 0; k + 1 < g.joints_ws.size(); ++k)
            mean_reach += glm::length(g.joints_ws[k + 1] - g.joints_ws[k]) / float(geom.size());
        depth += -glm::dot(g.joints_ws.back() - pb, up) / float(geom.size());
    }
    float h = map.standing_height_m > 0.0f ? map.standing_height_m : depth;
    if (!(h > 0.05f * mean_reach))
        return fail("standing_height_m", "the feet are not below the body in " + model +
                                             "'s bind pose (mean depth " + fmt(depth) +
                                             " m): pose it standing, or give standing_height_m");
    c.body.standing_height_m = h;
    d->notes.push_back(
        "standing height " + fmt(h) + " m" +
        (map.standing_height_m > 0.0f ? " (from the map)" : " (from the bind pose)"));

    const float range = map.hinge_range_deg * kPi / 180.0f;
    for (size_t i = 0; i < geom.size(); ++i) {
        const LegGeom& g = geom[i];
        const size_t nb = g.joints_ws.size() - 1;
        std::vector<vec3> j_bs(nb + 1);
        for (size_t k = 0; k <= nb; ++k) j_bs[k] = to_bs * (g.joints_ws[k] - pb);
        loco::LegDesc leg;
        leg.hip_bs = j_bs[0];
        leg.side = leg.hip_bs.x > 1e-6f    ? loco::Side::kRight
                   : leg.hip_bs.x < -1e-6f ? loco::Side::kLeft
                                           : loco::Side::kCenter;
        leg.name = map.legs[i].name;
        if (leg.name.empty())
            leg.name = std::string(leg.side == loco::Side::kLeft    ? "L"
                                   : leg.side == loco::Side::kRight ? "R"
                                                                    : "C") +
                       std::to_string(i + 1);
        for (size_t k = 0; k < nb; ++k) {
            loco::SegmentDesc s;
            s.length_m = glm::length(j_bs[k + 1] - j_bs[k]);
            leg.segments.push_back(s);
        }
        const float reach = loco::legReach(leg);
        vec3 foot(j_bs[nb].x, -h, j_bs[nb].z);
        // A foot beyond 0.9 of the reach (a leg straight in the bind pose) comes in.
        const vec3 d_foot = foot - leg.hip_bs;
        if (glm::length(d_foot) > 0.9f * reach) {
            const float dy = foot.y - leg.hip_bs.y;
            const float want = std::sqrt(std::max(0.0f, 0.81f * reach * reach - dy * dy));
            const vec2 hor(d_foot.x, d_foot.z);
            if (!(glm::length(hor) > 0.0f) || !(want > 0.05f * reach))
                return fail("legs[" + std::to_string(i) + "]", "leg '" + leg.name +
                                                                   "' cannot reach the ground " +
                                                                   fmt(h) + " m below the body");
            const vec2 nh = glm::normalize(hor) * want;
            foot = vec3(leg.hip_bs.x + nh.x, foot.y, leg.hip_bs.z + nh.y);
            d->notes.push_back("leg " + leg.name + ": rest foot pulled in to 0.9 of its reach");
        }
        leg.rest_foot_bs = foot;
        // Bend hint: from the hip-foot line toward the rest knees.
        vec3 bend(0.0f);
        const vec3 a = j_bs[0], b = j_bs[nb];
        for (size_t k = 1; k < nb; ++k) {
            const vec3 ab = b - a;
            const float t = glm::dot(j_bs[k] - a, ab) / std::max(glm::dot(ab, ab), 1e-20f);
            bend += j_bs[k] - (a + ab * t);
        }
        leg.bend_hint_bs = safeNormalize(bend, vec3(0.0f, 1.0f, 0.0f));
        // Radii from the vertices around each bone (and the bones that follow it).
        for (size_t k = 0; k < nb; ++k) {
            double sum = 0.0;
            size_t count = 0;
            const int bone = d->legs[i].bones[k];
            for (const auto& v : rd.vertices) {
                int owner = v.node;
                while (owner >= 0 && owner != bone && !driven[size_t(owner)])
                    owner = rd.nodes[size_t(owner)].parent;
                if (owner != bone) continue;
                sum += segmentDistance(to_bs * (v.p_ws - pb), j_bs[k], j_bs[k + 1]);
                ++count;
            }
            const float len = leg.segments[k].length_m;
            const float r = count ? float(sum / double(count)) : 0.08f * len;
            leg.segments[k].radius_m = std::clamp(r, 0.02f * len, 0.3f * len);
        }
        leg.foot_radius_m = std::max(1.5f * leg.segments.back().radius_m, 0.03f * reach);
        // Joints: a cone at the hip, hinges about the rig's bending axes.
        const quat lf = loco::legFrame(leg);
        const quat to_lf = glm::conjugate(lf);
        vec3 last_axis(0.0f, 0.0f, 1.0f);
        for (size_t k = 0; k < nb; ++k) {
            loco::JointDesc& jd = leg.segments[k].joint;
            if (k == 0) {
                jd.kind = loco::JointKind::kCone;
                jd.cone_x_rad = 35.0f * kPi / 180.0f;
                jd.cone_y_rad = 30.0f * kPi / 180.0f;
                jd.twist_min_rad = -10.0f * kPi / 180.0f;
                jd.twist_max_rad = 10.0f * kPi / 180.0f;
                continue;
            }
            const vec3 d0 = to_lf * glm::normalize(j_bs[k] - j_bs[k - 1]);
            const vec3 d1 = to_lf * glm::normalize(j_bs[k + 1] - j_bs[k]);
            vec3 axis = glm::cross(d0, d1);
            // A straight joint bends like the one before it (or about the pitch axis).
            axis = glm::length(axis) > 1e-3f ? glm::normalize(axis) : last_axis;
            if (axis.z < 0.0f) axis = -axis;  // the pitch axis's orientation: + lifts
            last_axis = axis;
            jd.kind = loco::JointKind::kHinge;
            jd.axis_lf = axis;
            jd.min_rad = -range;
            jd.max_rad = range;
        }
        c.legs.push_back(std::move(leg));
    }

    // The body part: the box of the vertices skinned to the body bone (or to bones that
    // follow it), else one spanning the hips.
    {
        vec3 lo(1e30f), hi(-1e30f);
        for (const auto& v : rd.vertices) {
            int owner = v.node;
            while (owner >= 0 && owner != d->body && !driven[size_t(owner)])
                owner = rd.nodes[size_t(owner)].parent;
            if (owner != d->body) continue;
            const vec3 p = to_bs * (v.p_ws - pb);
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        loco::BodyPartDesc part;
        if (lo.x <= hi.x) {
            part.center_bs = 0.5f * (lo + hi);
            part.radii_m = glm::max(0.5f * (hi - lo), vec3(0.01f * mean_reach));
        } else {
            vec3 e(0.0f);
            for (const loco::LegDesc& l : c.legs) e = glm::max(e, glm::abs(l.hip_bs));
            part.radii_m = glm::max(e, vec3(0.1f * mean_reach));
            d->notes.push_back("no vertices on the body bone: its ellipsoid spans the hips");
        }
        c.body.parts.push_back(part);
    }
    c.body.color_rgba = 0xFF3A3A3Au;
    c.limits.max_speed_mps = map.max_speed_mps > 0.0f ? map.max_speed_mps : 1.35f * mean_reach;
    c.limits.max_accel_mps2 = 4.0f * c.limits.max_speed_mps;
    c.limits.max_turn_rate_radps = kPi;
    c.limits.max_slope_rad = kPi / 4;
    c.default_gait = !map.gait.empty()    ? map.gait
                     : c.legs.size() >= 6 ? "tripod"
                     : c.legs.size() >= 4 ? "tetrapod"
                                          : "wave";
    if (Status st = loco::validateCreature(c); !st)
        return Error{label + ": the creature derived from " + model +
                     " is not valid: " + st.error()};

    // Offsets: the rig's rest rotation in tarsus's frame for the same bone direction.
    for (size_t i = 0; i < d->legs.size(); ++i) {
        Data::Leg& leg = d->legs[i];
        const std::vector<vec3>& jw = geom[i].joints_ws;
        const quat root = glm::normalize(qb * loco::legFrame(c.legs[i]));
        std::vector<quat> frames(leg.bones.size());
        ik::initFrames(jw, root, root * ik::kBoneAxis_ls, frames);
        for (size_t k = 0; k < leg.bones.size(); ++k) {
            quat r;
            float s;
            (void)rotationScale(rd.rest_world[size_t(leg.bones[k])], r, s);
            leg.offsets.push_back(glm::normalize(glm::conjugate(frames[k]) * r));
        }
    }
    d->rig = rig.d_;
    RigBinding out;
    out.d_ = std::move(d);
    return std::shared_ptr<const RigBinding>(std::make_shared<RigBinding>(std::move(out)));
}

}  // namespace tarsus::gltf
