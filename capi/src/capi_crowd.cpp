// The C API's crowds: spawn, steer, step, and read poses into caller-owned arrays and
// the quality metrics (tarsus/c/tarsus.h). Every setter checks what loco::Crowd would
// ignore in silence (an unknown id, a NaN goal) and says so.

#include <cmath>

#include "capi_internal.h"

using namespace tarsus;
using capi::fail;
using capi::guard;

namespace {

static_assert(TARSUS_IK_TWO_BONE == int(loco::IkSolverKind::kTwoBone));
static_assert(TARSUS_LOD_OFFSCREEN == int(loco::LodLevel::kOffscreen));

constexpr size_t kCrowdDescMin = TARSUS_SIZE_THROUGH(tarsus_crowd_desc, lod_hysteresis_m);
constexpr size_t kSpawnDescMin = TARSUS_SIZE_THROUGH(tarsus_spawn_desc, up_ws);
constexpr size_t kStateMin = TARSUS_SIZE_THROUGH(tarsus_creature_state, steps_taken);
constexpr size_t kLayoutMin = TARSUS_SIZE_THROUGH(tarsus_pose_layout, bone_count);
constexpr size_t kPoseMin = TARSUS_SIZE_THROUGH(tarsus_pose, leg_capacity);
constexpr size_t kMetricsMin = TARSUS_SIZE_THROUGH(tarsus_metrics, nan_count);

tarsus_crowd_desc defaultCrowdDesc() {
    const loco::CrowdSettings s;
    tarsus_crowd_desc c{};
    c.struct_size = sizeof c;
    c.seed = s.seed;
    c.ik_iterations = s.ik_iterations;
    c.ik_solver = int32_t(s.ik_solver);
    c.trajectory_tests = s.trajectory_tests ? 1 : 0;
    c.quality_metrics = s.quality_metrics ? 1 : 0;
    c.separation_gain = s.separation_gain;
    c.block_size = s.block_size;
    c.lod_enabled = s.lod.enabled ? 1 : 0;
    c.lod_full_m = s.lod.full_m;
    c.lod_reduced_m = s.lod.reduced_m;
    c.lod_coarse_m = s.lod.coarse_m;
    c.lod_hysteresis_m = s.lod.hysteresis_m;
    return c;
}

// The settings of a crowd description, or an error message naming the field.
std::string toSettings(const tarsus_crowd_desc& c, loco::CrowdSettings& s) {
    if (c.ik_iterations < 1 || c.ik_iterations > 1000)
        return "ik_iterations: must be in [1, 1000], got " + std::to_string(c.ik_iterations);
    if (c.ik_solver < TARSUS_IK_FABRIK || c.ik_solver > TARSUS_IK_TWO_BONE)
        return "ik_solver: must be a TARSUS_IK_*, got " + std::to_string(c.ik_solver);
    if (!std::isfinite(c.separation_gain) || c.separation_gain < 0.0f)
        return "separation_gain: must be finite and >= 0";
    if (c.block_size < 1) return "block_size: must be >= 1, got " + std::to_string(c.block_size);
    const float lod[4] = {c.lod_full_m, c.lod_reduced_m, c.lod_coarse_m, c.lod_hysteresis_m};
    if (!capi::finite(lod, 4) || !(c.lod_full_m >= 0.0f && c.lod_reduced_m >= c.lod_full_m &&
                                   c.lod_coarse_m >= c.lod_reduced_m && c.lod_hysteresis_m >= 0.0f))
        return "lod_*_m: must be finite with 0 <= full <= reduced <= coarse and hysteresis >= 0, "
               "got " +
               capi::formatVec(lod, 4);
    s.seed = c.seed;
    s.ik_iterations = c.ik_iterations;
    s.ik_solver = loco::IkSolverKind(c.ik_solver);
    s.trajectory_tests = c.trajectory_tests != 0;
    s.quality_metrics = c.quality_metrics != 0;
    s.separation_gain = c.separation_gain;
    s.block_size = c.block_size;
    s.lod.enabled = c.lod_enabled != 0;
    s.lod.full_m = c.lod_full_m;
    s.lod.reduced_m = c.lod_reduced_m;
    s.lod.coarse_m = c.lod_coarse_m;
    s.lod.hysteresis_m = c.lod_hysteresis_m;
    return {};
}

tarsus_spawn_desc defaultSpawnDesc() {
    const loco::SpawnDesc s;
    tarsus_spawn_desc c{};
    c.struct_size = sizeof c;
    capi::fromVec3(s.position_ws, c.position_ws);
    c.heading_rad = s.heading_rad;
    capi::fromVec3(s.up_ws, c.up_ws);
    return c;
}

// The crowd's error for a NULL crowd or an id it does not hold, else TARSUS_OK.
tarsus_status checkId(const char* fn, const tarsus_crowd* crowd, tarsus_creature_id id) {
    if (!crowd) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "crowd is NULL");
    if (!crowd->crowd->contains(id))
        return fail(TARSUS_ERROR_UNKNOWN_ID, fn,
                    "id: no creature " + std::to_string(id) + " in this crowd");
    return TARSUS_OK;
}

tarsus_status checkVec(const char* fn, const char* name, const float* v, int n) {
    if (!v) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, std::string(name) + " is NULL");
    if (!capi::finite(v, n))
        return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn,
                    std::string(name) + ": must be finite, got " + capi::formatVec(v, n));
    return TARSUS_OK;
}

tarsus_pose_layout layoutOf(const loco::PoseView& p) {
    tarsus_pose_layout l{};
    l.struct_size = sizeof l;
    l.body_segment_count = uint32_t(p.body.size());
    l.leg_count = uint32_t(p.leg_count);
    for (size_t i = 0; i < p.leg_count; ++i) {
        const loco::LegPoseView leg = p.leg(i);
        l.joint_count += uint32_t(leg.joints_ws.size());
        l.bone_count += uint32_t(leg.frames_ws.size());
    }
    return l;
}

// "NAME: needs N elements, got M" when a non-NULL array is too small.
std::string checkCapacity(const char* name, const void* array, uint32_t capacity, uint32_t needed) {
    if (!array || capacity >= needed) return {};
    return std::string(name) + ": needs " + std::to_string(needed) +
           " elements, got a capacity of " + std::to_string(capacity);
}

}  // namespace

extern "C" {

tarsus_status tarsus_crowd_desc_init(tarsus_crowd_desc* desc, size_t struct_size) {
    constexpr const char* fn = "tarsus_crowd_desc_init";
    return guard(fn, [&] {
        return capi::initSized(fn, desc, struct_size, kCrowdDescMin, defaultCrowdDesc());
    });
}

tarsus_status tarsus_crowd_create(tarsus_world* world, const tarsus_crowd_desc* desc,
                                  tarsus_crowd** out) {
    constexpr const char* fn = "tarsus_crowd_create";
    return guard(fn, [&]() -> tarsus_status {
        if (!out) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out is NULL");
        *out = nullptr;
        if (!world) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "world is NULL");
        tarsus_crowd_desc c = defaultCrowdDesc();
        if (desc)
            if (tarsus_status s = capi::readSized(fn, "desc", desc, kCrowdDescMin, c); s) return s;
        loco::CrowdSettings settings;
        if (std::string m = toSettings(c, settings); !m.empty())
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, "desc." + m);
        world->state->commitIfDirty();
        auto crowd = std::make_unique<tarsus_crowd>();
        crowd->world = world->state;
        crowd->crowd = std::make_unique<loco::Crowd>(world->state->world, settings);
        *out = crowd.release();
        return TARSUS_OK;
    });
}

void tarsus_crowd_destroy(tarsus_crowd* crowd) { delete crowd; }

tarsus_status tarsus_spawn_desc_init(tarsus_spawn_desc* desc, size_t struct_size) {
    constexpr const char* fn = "tarsus_spawn_desc_init";
    return guard(fn, [&] {
        return capi::initSized(fn, desc, struct_size, kSpawnDescMin, defaultSpawnDesc());
    });
}

tarsus_status tarsus_crowd_spawn(tarsus_crowd* crowd, const tarsus_creature* creature,
                                 const tarsus_gait* gait, const tarsus_spawn_desc* at,
                                 tarsus_creature_id* out_id) {
    constexpr const char* fn = "tarsus_crowd_spawn";
    return guard(fn, [&]() -> tarsus_status {
        if (out_id) *out_id = TARSUS_NO_CREATURE;
        if (!crowd) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "crowd is NULL");
        if (!creature) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "creature is NULL");
        if (!gait) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "gait is NULL");
        tarsus_spawn_desc c = defaultSpawnDesc();
        if (at)
            if (tarsus_status s = capi::readSized(fn, "at", at, kSpawnDescMin, c); s) return s;
        const loco::SpawnDesc spawn{capi::toVec3(c.position_ws), c.heading_rad,
                                    capi::toVec3(c.up_ws)};
        crowd->world->commitIfDirty();
        auto id = crowd->crowd->spawn(creature->desc, gait->desc, spawn);
        if (!id) return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, id.error());
        if (out_id) *out_id = *id;
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_remove(tarsus_crowd* crowd, tarsus_creature_id id) {
    constexpr const char* fn = "tarsus_crowd_remove";
    return guard(fn, [&]() -> tarsus_status {
        if (tarsus_status s = checkId(fn, crowd, id); s) return s;
        crowd->crowd->remove(id);
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_set_goal(tarsus_crowd* crowd, tarsus_creature_id id,
                                    const float goal_ws[3]) {
    constexpr const char* fn = "tarsus_crowd_set_goal";
    return guard(fn, [&]() -> tarsus_status {
        if (tarsus_status s = checkId(fn, crowd, id); s) return s;
        if (tarsus_status s = checkVec(fn, "goal_ws", goal_ws, 3); s) return s;
        crowd->crowd->setGoal(id, capi::toVec3(goal_ws));
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_set_path(tarsus_crowd* crowd, tarsus_creature_id id,
                                    const float* waypoints_ws, uint32_t count) {
    constexpr const char* fn = "tarsus_crowd_set_path";
    return guard(fn, [&]() -> tarsus_status {
        if (tarsus_status s = checkId(fn, crowd, id); s) return s;
        if (!waypoints_ws && count > 0)
            return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "waypoints_ws is NULL");
        std::vector<vec3> points(count);
        for (uint32_t i = 0; i < count; ++i) {
            const std::string name = "waypoints_ws[" + std::to_string(i) + "]";
            if (tarsus_status s = checkVec(fn, name.c_str(), waypoints_ws + 3 * i, 3); s) return s;
            points[i] = capi::toVec3(waypoints_ws + 3 * i);
        }
        crowd->crowd->setPath(id, points);
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_set_velocity(tarsus_crowd* crowd, tarsus_creature_id id,
                                        const float velocity_ws[3], float heading_rad) {
    constexpr const char* fn = "tarsus_crowd_set_velocity";
    return guard(fn, [&]() -> tarsus_status {
        if (tarsus_status s = checkId(fn, crowd, id); s) return s;
        if (tarsus_status s = checkVec(fn, "velocity_ws", velocity_ws, 3); s) return s;
        if (!std::isfinite(heading_rad))
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, "heading_rad: must be finite");
        crowd->crowd->setDesiredVelocity(id, capi::toVec3(velocity_ws), heading_rad);
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_stop(tarsus_crowd* crowd, tarsus_creature_id id) {
    constexpr const char* fn = "tarsus_crowd_stop";
    return guard(fn, [&]() -> tarsus_status {
        if (tarsus_status s = checkId(fn, crowd, id); s) return s;
        crowd->crowd->stop(id);
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_set_gait(tarsus_crowd* crowd, tarsus_creature_id id,
                                    const tarsus_gait* gait) {
    constexpr const char* fn = "tarsus_crowd_set_gait";
    return guard(fn, [&]() -> tarsus_status {
        if (tarsus_status s = checkId(fn, crowd, id); s) return s;
        if (!gait) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "gait is NULL");
        if (Status s = crowd->crowd->setGait(id, gait->desc); !s)
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn, s.error());
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_set_camera(tarsus_crowd* crowd, const float camera_ws[3]) {
    constexpr const char* fn = "tarsus_crowd_set_camera";
    return guard(fn, [&]() -> tarsus_status {
        if (!crowd) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "crowd is NULL");
        if (tarsus_status s = checkVec(fn, "camera_ws", camera_ws, 3); s) return s;
        crowd->crowd->setCamera(capi::toVec3(camera_ws));
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_step(tarsus_crowd* crowd, float dt_s) {
    constexpr const char* fn = "tarsus_crowd_step";
    return guard(fn, [&]() -> tarsus_status {
        if (!crowd) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "crowd is NULL");
        if (!std::isfinite(dt_s) || !(dt_s > 0.0f))
            return fail(TARSUS_ERROR_INVALID_ARGUMENT, fn,
                        "dt_s: must be finite and > 0, got " + capi::formatFloat(dt_s));
        crowd->world->commitIfDirty();
        crowd->crowd->step(dt_s);
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_count(const tarsus_crowd* crowd, uint32_t* out_count) {
    constexpr const char* fn = "tarsus_crowd_count";
    return guard(fn, [&]() -> tarsus_status {
        if (!crowd) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "crowd is NULL");
        if (!out_count) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out_count is NULL");
        *out_count = uint32_t(crowd->crowd->size());
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_ids(const tarsus_crowd* crowd, tarsus_creature_id* ids,
                               uint32_t capacity, uint32_t* count) {
    constexpr const char* fn = "tarsus_crowd_ids";
    return guard(fn, [&]() -> tarsus_status {
        if (!crowd) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "crowd is NULL");
        const std::span<const loco::CreatureId> all = crowd->crowd->ids();
        if (count) *count = uint32_t(all.size());
        if (!ids) return TARSUS_OK;
        if (std::string m = checkCapacity("ids", ids, capacity, uint32_t(all.size())); !m.empty())
            return fail(TARSUS_ERROR_BUFFER_TOO_SMALL, fn, m);
        std::copy(all.begin(), all.end(), ids);
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_read_bodies(const tarsus_crowd* crowd, float* positions_ws,
                                       float* rotations_ws, uint32_t capacity, uint32_t* count) {
    constexpr const char* fn = "tarsus_crowd_read_bodies";
    return guard(fn, [&]() -> tarsus_status {
        if (!crowd) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "crowd is NULL");
        const std::span<const loco::CreatureId> all = crowd->crowd->ids();
        const uint32_t n = uint32_t(all.size());
        if (count) *count = n;
        for (const auto& [name, array] :
             {std::pair{"positions_ws", static_cast<const void*>(positions_ws)},
              std::pair{"rotations_ws", static_cast<const void*>(rotations_ws)}})
            if (std::string m = checkCapacity(name, array, capacity, n); !m.empty())
                return fail(TARSUS_ERROR_BUFFER_TOO_SMALL, fn, m);
        for (uint32_t i = 0; i < n; ++i) {
            const loco::BodyTransform& b = crowd->crowd->pose(all[i]).body.front();
            if (positions_ws) capi::fromVec3(b.position_ws, positions_ws + 3 * i);
            if (rotations_ws) capi::fromQuat(b.orientation_ws, rotations_ws + 4 * i);
        }
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_creature_state(const tarsus_crowd* crowd, tarsus_creature_id id,
                                          tarsus_creature_state* out) {
    constexpr const char* fn = "tarsus_crowd_creature_state";
    return guard(fn, [&]() -> tarsus_status {
        if (tarsus_status s = checkId(fn, crowd, id); s) return s;
        const loco::Crowd& c = *crowd->crowd;
        const loco::PoseView p = c.pose(id);
        tarsus_creature_state st{};
        capi::fromVec3(c.position(id), st.position_ws);
        st.heading_rad = c.heading(id);
        capi::fromVec3(p.velocity_ws, st.velocity_ws);
        st.duty_factor = p.duty_factor;
        st.tempo_hz = p.tempo_hz;
        st.lod = int32_t(p.lod);
        st.steps_taken = c.stepsTaken(id);
        return capi::writeSized(fn, "out", out, kStateMin, st);
    });
}

tarsus_status tarsus_crowd_pose_layout(const tarsus_crowd* crowd, tarsus_creature_id id,
                                       tarsus_pose_layout* out) {
    constexpr const char* fn = "tarsus_crowd_pose_layout";
    return guard(fn, [&]() -> tarsus_status {
        if (tarsus_status s = checkId(fn, crowd, id); s) return s;
        return capi::writeSized(fn, "out", out, kLayoutMin, layoutOf(crowd->crowd->pose(id)));
    });
}

tarsus_status tarsus_crowd_read_pose(const tarsus_crowd* crowd, tarsus_creature_id id,
                                     tarsus_pose* pose) {
    constexpr const char* fn = "tarsus_crowd_read_pose";
    return guard(fn, [&]() -> tarsus_status {
        if (tarsus_status s = checkId(fn, crowd, id); s) return s;
        tarsus_pose o{};
        if (tarsus_status s = capi::readSized(fn, "pose", pose, kPoseMin, o); s) return s;
        const loco::PoseView p = crowd->crowd->pose(id);
        const tarsus_pose_layout l = layoutOf(p);
        const std::string too_small[] = {
            checkCapacity("pose.body_positions_ws", o.body_positions_ws, o.body_capacity,
                          l.body_segment_count),
            checkCapacity("pose.body_rotations_ws", o.body_rotations_ws, o.body_capacity,
                          l.body_segment_count),
            checkCapacity("pose.joint_positions_ws", o.joint_positions_ws, o.joint_capacity,
                          l.joint_count),
            checkCapacity("pose.bone_rotations_ws", o.bone_rotations_ws, o.bone_capacity,
                          l.bone_count),
            checkCapacity("pose.bone_rotations_ls", o.bone_rotations_ls, o.bone_capacity,
                          l.bone_count),
            checkCapacity("pose.leg_joint_counts", o.leg_joint_counts, o.leg_capacity, l.leg_count),
            checkCapacity("pose.leg_root_rotations_ws", o.leg_root_rotations_ws, o.leg_capacity,
                          l.leg_count),
            checkCapacity("pose.leg_targets_ws", o.leg_targets_ws, o.leg_capacity, l.leg_count),
            checkCapacity("pose.leg_phases", o.leg_phases, o.leg_capacity, l.leg_count),
            checkCapacity("pose.leg_swing_progress", o.leg_swing_progress, o.leg_capacity,
                          l.leg_count),
            checkCapacity("pose.leg_in_stance", o.leg_in_stance, o.leg_capacity, l.leg_count),
        };
        for (const std::string& m : too_small)
            if (!m.empty()) return fail(TARSUS_ERROR_BUFFER_TOO_SMALL, fn, m);
        for (size_t b = 0; b < p.body.size(); ++b) {
            if (o.body_positions_ws)
                capi::fromVec3(p.body[b].position_ws, o.body_positions_ws + 3 * b);
            if (o.body_rotations_ws)
                capi::fromQuat(p.body[b].orientation_ws, o.body_rotations_ws + 4 * b);
        }
        size_t joint = 0, bone = 0;
        for (size_t i = 0; i < p.leg_count; ++i) {
            const loco::LegPoseView leg = p.leg(i);
            for (const vec3& j : leg.joints_ws) {
                if (o.joint_positions_ws) capi::fromVec3(j, o.joint_positions_ws + 3 * joint);
                ++joint;
            }
            for (size_t k = 0; k < leg.frames_ws.size(); ++k, ++bone) {
                if (o.bone_rotations_ws)
                    capi::fromQuat(leg.frames_ws[k], o.bone_rotations_ws + 4 * bone);
                if (o.bone_rotations_ls)
                    capi::fromQuat(leg.localRotation(k), o.bone_rotations_ls + 4 * bone);
            }
            if (o.leg_joint_counts) o.leg_joint_counts[i] = uint32_t(leg.joints_ws.size());
            if (o.leg_root_rotations_ws)
                capi::fromQuat(leg.root_frame_ws, o.leg_root_rotations_ws + 4 * i);
            if (o.leg_targets_ws) capi::fromVec3(leg.target_ws, o.leg_targets_ws + 3 * i);
            if (o.leg_phases) o.leg_phases[i] = leg.phase;
            if (o.leg_swing_progress) o.leg_swing_progress[i] = leg.swing_progress;
            if (o.leg_in_stance) o.leg_in_stance[i] = leg.in_stance ? 1 : 0;
        }
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_metrics(const tarsus_crowd* crowd, tarsus_metrics* out) {
    constexpr const char* fn = "tarsus_crowd_metrics";
    return guard(fn, [&]() -> tarsus_status {
        if (!crowd) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "crowd is NULL");
        const loco::Metrics m = crowd->crowd->metrics();
        // A new metric: one line here, appended in the same order as in tarsus_metrics.
        tarsus_metrics c{};
        c.stance_slide_mm_max = m.stance_slide_mm_max;
        c.stance_slide_mm_mean = m.stance_slide_mm_mean;
        c.penetration_mm_max = m.penetration_mm_max;
        c.penetration_vertical_mm_max = m.penetration_vertical_mm_max;
        c.ik_error_mm_p99 = m.ik_error_mm_p99;
        c.ik_error_mm_max = m.ik_error_mm_max;
        c.overextension_count = m.overextension_count;
        c.footstep_failures = m.footstep_failures;
        c.steps_taken = m.steps_taken;
        c.distance_m = m.distance_m;
        c.nan_count = m.nan_count;
        c.joint_limit_beyond_2deg_share = m.joint_limit_beyond_2deg_share;
        c.joint_limit_deg_max = m.joint_limit_deg_max;
        c.leg_contact_share = m.leg_contact_share;
        c.foot_order_swap_share = m.foot_order_swap_share;
        c.vertical_accel_g_max = m.vertical_accel_g_max;
        c.body_overlap_pair_frames = m.body_overlap_pair_frames;
        c.goal_reached_share = m.goal_reached_share;
        c.progress_share = m.progress_share;
        return capi::writeSized(fn, "out", out, kMetricsMin, c);
    });
}

tarsus_status tarsus_crowd_reset_metrics(tarsus_crowd* crowd) {
    constexpr const char* fn = "tarsus_crowd_reset_metrics";
    return guard(fn, [&]() -> tarsus_status {
        if (!crowd) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "crowd is NULL");
        crowd->crowd->resetMetrics();
        return TARSUS_OK;
    });
}

tarsus_status tarsus_crowd_pose_hash(const tarsus_crowd* crowd, uint64_t* out_hash) {
    constexpr const char* fn = "tarsus_crowd_pose_hash";
    return guard(fn, [&]() -> tarsus_status {
        if (!crowd) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "crowd is NULL");
        if (!out_hash) return fail(TARSUS_ERROR_NULL_ARGUMENT, fn, "out_hash is NULL");
        *out_hash = crowd->crowd->poseHash();
        return TARSUS_OK;
    });
}

}  // extern "C"
