#include "report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tarsus/scene/json_file.h"
#include "tarsus/core/atomic_file.h"
#include "tarsus/core/hash.h"

namespace tarsus::sim {

std::string reportToJson(const SimReport& r) {
    using scene::Json;
    Json o = Json::object();
    o["scene"] = r.scene;
    o["creatures"] = r.creatures;
    o["frames"] = r.frames;
    o["seconds_simulated"] = r.seconds_simulated;
    o["wall_seconds"] = r.wall_seconds;
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(r.pose_hash));
    o["pose_hash"] = hex;
    o["dt_s"] = r.dt_s;
    o["threads"] = r.threads;
    o["seed"] = r.seed;
    const loco::Metrics& m = r.metrics;
    Json mj = Json::object();
    mj["stance_slide_mm_max"] = m.stance_slide_mm_max;
    mj["stance_slide_mm_mean"] = m.stance_slide_mm_mean;
    mj["penetration_mm_max"] = m.penetration_mm_max;
    mj["penetration_vertical_mm_max"] = m.penetration_vertical_mm_max;
    mj["ik_error_mm_p99"] = m.ik_error_mm_p99;
    mj["ik_error_mm_max"] = m.ik_error_mm_max;
    mj["overextension_count"] = m.overextension_count;
    mj["footstep_failures"] = m.footstep_failures;
    mj["steps_taken"] = m.steps_taken;
    mj["distance_m"] = m.distance_m;
    mj["nan_count"] = m.nan_count;
    Json rj = Json::object();
    for (size_t k = 0; k < loco::kRecoveryRungs; ++k)
        rj[loco::recoveryRungName(loco::RecoveryRung(k))] = m.recovery[k];
    mj["recovery"] = std::move(rj);
    mj["plans"] = m.plans;
    mj["replans"] = m.replans;
    mj["plan_rays"] = m.plan_rays;
    o["metrics"] = std::move(mj);
    const loco::StageTimes& t = r.stage_times;
    Json sj = Json::object();
    sj["controller_ms"] = double(t.controller_ns) * 1e-6;
    sj["gait_ms"] = double(t.gait_ns) * 1e-6;
    sj["planner_ms"] = double(t.planner_ns) * 1e-6;
    sj["pelvis_ms"] = double(t.pelvis_ns) * 1e-6;
    sj["ik_ms"] = double(t.ik_ns) * 1e-6;
    sj["step_ms"] = double(t.step_ns) * 1e-6;
    sj["rays"] = t.rays;
    Json fj = Json::object();
    for (size_t k = 0; k < loco::kFrameStageCount; ++k)
        fj[loco::frameStageName(k)] = Json{{"ms", double(t.stage_ns[k]) * 1e-6},
                                           {"rays", t.stage_rays[k]}};
    sj["frame"] = std::move(fj);
    o["stages"] = std::move(sj);
    o["lost_count"] = r.timeline.empty() ? size_t(0) : r.timeline.back().lost;
    Json lost = Json::array();
    for (size_t i = 0; i < r.lost.size() && i < 100; ++i) {
        const SimReport::Lost& l = r.lost[i];
        Json e = Json::object();
        e["id"] = l.creature.id;
        e["creature"] = l.name;
        e["reason"] = lostReasonName(l.creature.reason);
        const vec3& p = l.creature.position_ws;
        if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
            e["position"] = Json::array({p.x, p.y, p.z});
        else
            e["position"] = nullptr;
        lost.push_back(std::move(e));
    }
    o["lost"] = std::move(lost);
    o["peak_rss_kb"] = r.peak_rss_kb;
    Json tl = Json::array();
    for (const SimSample& s : r.timeline) {
        Json e = Json::object();
        e["t_s"] = s.t_s;
        e["wall_s"] = s.wall_s;
        e["rss_kb"] = s.rss_kb;
        e["lost"] = s.lost;
        e["nan_count"] = s.nan_count;
        tl.push_back(std::move(e));
    }
    o["timeline"] = std::move(tl);
    return scene::prettyJson(o);
}

const char* lostReasonName(LostReason reason) {
    switch (reason) {
        case LostReason::kNotFinite: return "not_finite";
        case LostReason::kOutside: return "outside";
        case LostReason::kSunk: return "sunk";
    }
    return "unknown";
}

std::vector<LostCreature> findLostCreatures(const loco::Crowd& crowd,
                                            const world::GroundQuery& ground,
                                            const world::Bounds& b, uint32_t terrain_geometry_id) {
    constexpr float kSideMargin = 1.0f, kAbove = 100.0f;
    std::vector<LostCreature> lost;
    for (const loco::CreatureId id : crowd.ids()) {
        const loco::PoseView pose = crowd.pose(id);
        if (pose.body.empty()) continue;
        const vec3 p = pose.body.front().position_ws;
        const bool finite = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
        if (!finite) {
            lost.push_back({id, LostReason::kNotFinite, p});
            continue;
        }
        if (p.x < b.min_ws.x - kSideMargin || p.x > b.max_ws.x + kSideMargin ||
            p.z < b.min_ws.z - kSideMargin || p.z > b.max_ws.z + kSideMargin ||
            p.y < b.min_ws.y - kSideMargin || p.y > b.max_ws.y + kAbove) {
            lost.push_back({id, LostReason::kOutside, p});
            continue;
        }
        // Sunk: every foot under the terrain surface (the terrain straight above it, by
        // more than a tenth of the creature's extent). A body that dips into a bump, or
        // stands in a crevasse with its body inside a steep wall, keeps its feet on the
        // surface and is not lost.
        float extent = 0.0f;
        bool joints_finite = true;
        for (size_t i = 0; i < pose.leg_count; ++i)
            for (const vec3& j : pose.leg(i).joints_ws) {
                joints_finite =
                    joints_finite && std::isfinite(j.x) && std::isfinite(j.y) && std::isfinite(j.z);
                extent = std::max(extent, glm::distance(j, p));
            }
        if (!joints_finite || !std::isfinite(extent)) {
            lost.push_back({id, LostReason::kNotFinite, p});
            continue;
        }
        size_t feet = 0, buried = 0;
        for (size_t i = 0; i < pose.leg_count; ++i) {
            const auto joints = pose.leg(i).joints_ws;
            if (joints.empty()) continue;
            ++feet;
            world::Ray up;
            up.origin_ws = joints.back() + vec3(0.0f, 0.1f * extent + 0.01f, 0.0f);
            up.direction_ws = vec3(0.0f, 1.0f, 0.0f);
            up.t_max_m = b.max_ws.y - up.origin_ws.y + kSideMargin;
            if (!(up.t_max_m > 0.0f)) continue;
            const world::RayHit h = ground.raycast(up);
            if (h.hit && h.geometry_id == terrain_geometry_id) ++buried;
        }
        if (feet > 0 && buried == feet) lost.push_back({id, LostReason::kSunk, p});
    }
    return lost;
}

size_t countLostCreatures(const loco::Crowd& crowd, const world::GroundQuery& ground,
                          const world::Bounds& b, uint32_t terrain_geometry_id) {
    return findLostCreatures(crowd, ground, b, terrain_geometry_id).size();
}

Status writeReport(const SimReport& report, const std::string& path) {
    return writeFileAtomic(path, reportToJson(report));
}

void FootTrace::addFrame(uint64_t frame, double time_s, const loco::Crowd& crowd) {
    char buf[160];
    for (const loco::CreatureId id : crowd.ids()) {
        const loco::PoseView pose = crowd.pose(id);
        for (size_t i = 0; i < pose.leg_count; ++i) {
            const loco::LegPoseView leg = pose.leg(i);
            if (leg.joints_ws.empty()) continue;
            const vec3& f = leg.joints_ws.back();
            const int n =
                std::snprintf(buf, sizeof buf, "%llu,%.6f,%u,%zu,%.7g,%.7g,%.7g,%d\n",
                              static_cast<unsigned long long>(frame), time_s, id, i, double(f.x),
                              double(f.y), double(f.z), leg.in_stance ? 1 : 0);
            text_.append(buf, size_t(n));
            ++rows_;
        }
    }
}

Status FootTrace::save(const std::string& path) const { return writeFileAtomic(path, text_); }

}  // namespace tarsus::sim
