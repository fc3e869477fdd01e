#include "report.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "tarsus/core/atomic_file.h"
#include "tarsus/core/hash.h"
#include "tarsus/scene/json_file.h"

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
    for (const loco::MetricField& f : loco::metricFields()) {
        if (f.real)
            mj[f.name] = m.*f.real;
        else
            mj[f.name] = m.*f.count;
    }
    Json rj = Json::object(), wj = Json::object();
    for (size_t k = 0; k < loco::kRecoveryRungs; ++k) {
        rj[loco::recoveryRungName(loco::RecoveryRung(k))] = m.recovery[k];
        wj[loco::recoveryRungName(loco::RecoveryRung(k))] = m.recovery_wins[k];
    }
    mj["recovery"] = std::move(rj);
    mj["recovery_wins"] = std::move(wj);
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

namespace {

// Whether `foot` is inside the terrain by more than `tolerance_m`: an odd number of terrain
// surfaces straight above `tolerance_m` over it (each surface crossed going up leaves or
// enters the solid: a street under a slab has two above, its top and its underside), and
// no terrain surface within `tolerance_m` of it below that point, which a foot standing on
// a street under a one-sided overhang (a scanned roof or balcony) has.
bool insideTerrain(const world::GroundQuery& ground, const vec3& foot, float tolerance_m,
                   const world::Bounds& b, uint32_t terrain_id) {
    constexpr int kMaxCrossings = 32;
    const vec3 up(0.0f, 1.0f, 0.0f);
    world::Ray ray;
    ray.origin_ws = foot + up * tolerance_m;
    ray.direction_ws = up;
    int crossings = 0;
    for (int k = 0; k < kMaxCrossings; ++k) {
        ray.t_max_m = b.max_ws.y - ray.origin_ws.y + 1.0f;
        if (!(ray.t_max_m > 0.0f)) break;
        const world::RayHit h = ground.raycast(ray);
        if (!h.hit) break;
        if (h.geometry_id == terrain_id) ++crossings;
        ray.origin_ws = h.point_ws + up * 1e-4f;
    }
    if (crossings % 2 == 0) return false;
    return !ground.groundBelow(foot, up, tolerance_m, tolerance_m).hit;
}

}  // namespace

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
        // Sunk: every foot inside the terrain, by more than a tenth of the creature's
        // extent. A body that dips into a bump, or stands in a crevasse with its body
        // inside a steep wall, keeps its feet on the surface and is not lost; nor is one
        // standing under an overhang, a bridge or a roof: terrain above a foot is not the
        // foot inside it.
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
        const float tolerance = 0.1f * extent + 0.01f;
        size_t feet = 0, buried = 0;
        for (size_t i = 0; i < pose.leg_count; ++i) {
            const auto joints = pose.leg(i).joints_ws;
            if (joints.empty()) continue;
            ++feet;
            if (insideTerrain(ground, joints.back(), tolerance, b, terrain_geometry_id)) ++buried;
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

namespace {

// A CSV field: quoted when it holds a comma, a quote or a line break.
std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) {
        if (c == '"') q += '"';
        q += c;
    }
    return q + "\"";
}

}  // namespace

PoseRecord::~PoseRecord() {
    if (file_) {
        std::fclose(file_);
        ::unlink(tmp_.c_str());
    }
}

Status PoseRecord::open(const std::string& path) {
    if (path.empty()) return Error{"(empty path): cannot record to an empty file name"};
    path_ = path;
    tmp_ = path + ".tmp-XXXXXX";
    const int fd = ::mkstemp(tmp_.data());
    if (fd < 0) return Error{path + ": cannot create a temporary file: " + std::strerror(errno)};
    ::fchmod(fd, 0644);
    file_ = ::fdopen(fd, "wb");
    if (!file_) {
        ::close(fd);
        ::unlink(tmp_.c_str());
        return Error{path + ": cannot open: " + std::strerror(errno)};
    }
    buffer_ = std::string(kHeader) + "\n";
    return {};
}

void PoseRecord::flush() {
    if (file_ && !buffer_.empty() && error_.empty() &&
        std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
        error_ = path_ + ": write failed: " + std::strerror(errno);
    buffer_.clear();
}

Status PoseRecord::save() {
    if (!file_) return Error{path_ + ": the record was not opened"};
    flush();
    if (error_.empty() && (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0))
        error_ = path_ + ": flush failed: " + std::strerror(errno);
    if (std::fclose(file_) != 0 && error_.empty())
        error_ = path_ + ": flush failed: " + std::strerror(errno);
    file_ = nullptr;
    if (error_.empty() && ::rename(tmp_.c_str(), path_.c_str()) != 0)
        error_ = path_ + ": rename failed: " + std::strerror(errno);
    if (!error_.empty()) {
        ::unlink(tmp_.c_str());
        return Error{error_};
    }
    return {};
}

void PoseRecord::addFrame(uint64_t frame, double time_s, const loco::Crowd& crowd,
                          const std::function<std::string(loco::CreatureId)>& name) {
    char buf[320];
    for (const loco::CreatureId id : crowd.ids()) {
        const loco::PoseView pose = crowd.pose(id);
        char head[96];
        std::snprintf(head, sizeof head, "%llu,%.6f,%u,", static_cast<unsigned long long>(frame),
                      time_s, id);
        const std::string who = std::string(head) + csvField(name ? name(id) : std::string());
        vec3 goal(0.0f);
        const bool has_goal = crowd.walkTarget(id, &goal);
        for (size_t s = 0; s < pose.body.size(); ++s) {
            const loco::BodyTransform& b = pose.body[s];
            const quat& q = b.orientation_ws;
            int n = std::snprintf(
                buf, sizeof buf, ",body,%zu,,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,,,", s,
                double(b.position_ws.x), double(b.position_ws.y), double(b.position_ws.z),
                double(q.w), double(q.x), double(q.y), double(q.z));
            if (s == 0 && has_goal)
                n += std::snprintf(buf + n, sizeof buf - size_t(n), "%.7g,%.7g,%.7g\n",
                                   double(goal.x), double(goal.y), double(goal.z));
            else
                n += std::snprintf(buf + n, sizeof buf - size_t(n), ",,\n");
            buffer_ += who;
            buffer_.append(buf, size_t(n));
            ++rows_;
        }
        for (size_t i = 0; i < pose.leg_count; ++i) {
            const loco::LegPoseView leg = pose.leg(i);
            for (size_t k = 0; k < leg.joints_ws.size(); ++k) {
                const vec3& p = leg.joints_ws[k];
                int n = std::snprintf(buf, sizeof buf, ",joint,%zu,%zu,%.7g,%.7g,%.7g,", i, k,
                                      double(p.x), double(p.y), double(p.z));
                if (k < leg.frames_ws.size()) {
                    const quat& q = leg.frames_ws[k];
                    n += std::snprintf(buf + n, sizeof buf - size_t(n), "%.7g,%.7g,%.7g,%.7g,",
                                       double(q.w), double(q.x), double(q.y), double(q.z));
                } else {
                    n += std::snprintf(buf + n, sizeof buf - size_t(n), ",,,,");
                }
                n += std::snprintf(buf + n, sizeof buf - size_t(n), "%.6f,%d,,,\n",
                                   double(leg.phase), leg.in_stance ? 1 : 0);
                buffer_ += who;
                buffer_.append(buf, size_t(n));
                ++rows_;
            }
        }
    }
    if (buffer_.size() >= (size_t(1) << 20)) flush();
}

}  // namespace tarsus::sim
