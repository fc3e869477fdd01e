// Crowd: the frame for many creatures.
//
// Design note. Abdul Karim et al. 2013 animated dozens of creatures with level of detail;
// tarsus aims at tens of thousands on two cores. Creatures live in crowd-wide tables
// (frame.h): one array of creature state and one array per leg field over every leg.
// Creatures are independent within a frame except for separation steering, which reads a
// snapshot of every position taken before the parallel part (a sorted uniform grid, its
// cells found by hashing), so a creature's update depends only on its own rows, the
// read-only world and that snapshot: poses are bitwise identical whatever the number of
// threads or the block size. The parallel part is a tbb::parallel_for over blocks of
// creatures; inside a block the frame's stages (kFrameStages) run one after the other,
// each over all the block's creatures, with one clock read per stage. Metrics are
// accumulated per block in plain integers and merged with atomics, so they too are
// independent of the split. Nothing allocates per frame after warm-up: the tables and
// grid vectors keep their capacity, and each worker has its own scratch.

#include "tarsus/locomotion/crowd.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "frame.h"
#include "plausibility_tracker.h"
#include "separation.h"
#include "tarsus/core/hash.h"
#include "tarsus/core/timer.h"

namespace tarsus::loco {
namespace {

void hashString(Hasher& h, const std::string& s) {
    h.value(s.size());
    h.bytes(s.data(), s.size());
}

uint64_t hashCreatureDesc(const CreatureDesc& d) {
    Hasher h;
    hashString(h, d.name);
    h.value(d.body.segment_count);
    h.value(d.body.segment_spacing_m);
    h.value(d.body.standing_height_m);
    h.value(d.body.color_rgba);
    for (const BodyPartDesc& p : d.body.parts) h.value(p);
    for (const LegDesc& l : d.legs) {
        hashString(h, l.name);
        h.value(l.side);
        h.value(l.body_segment);
        h.value(l.hip_bs);
        h.value(l.rest_foot_bs);
        h.value(l.bend_hint_bs);
        h.value(l.foot_radius_m);
        // Field by field: JointDesc has padding after its kind, which would hash whatever
        // bytes happen to be there (equal creatures would then not share a model).
        for (const SegmentDesc& s : l.segments) {
            const JointDesc& j = s.joint;
            h.value(s.length_m);
            h.value(s.radius_m);
            h.value(uint32_t(j.kind));
            h.value(j.axis_lf);
            h.value(j.min_rad);
            h.value(j.max_rad);
            h.value(j.cone_x_rad);
            h.value(j.cone_y_rad);
            h.value(j.twist_min_rad);
            h.value(j.twist_max_rad);
        }
    }
    h.value(d.limits);
    hashString(h, d.default_gait);
    return h.digest();
}

}  // namespace

const char* frameStageName(size_t index) {
    return index < kFrameStageCount ? kFrameStages[index].name : "unknown";
}

quat LegPoseView::localRotation(size_t bone) const {
    if (bone >= frames_ws.size()) return quat(1, 0, 0, 0);
    const quat parent = bone == 0 ? root_frame_ws : frames_ws[bone - 1];
    return glm::normalize(glm::conjugate(parent) * frames_ws[bone]);
}

LegPoseView PoseView::leg(size_t i) const {
    LegPoseView v;
    const Creature* c = creature_;
    if (!c || !tables_ || i >= c->legCount()) return v;
    const LegModel& l = c->model->legs[i];
    const LegArrays L = tables_->legs(*c);
    v.joints_ws = std::span<const vec3>(L.joints_ws + l.joint_begin, l.bone_count + 1);
    v.frames_ws = std::span<const quat>(L.frames_ws + l.bone_begin, l.bone_count);
    // From the body as it is now (the stages' copy is not kept at every level of detail).
    v.root_frame_ws = glm::normalize(L.body[l.body_segment].orientation_ws * l.leg_frame_bs);
    v.target_ws = L.ik_target_ws[i];
    v.in_stance = !(L.flags[i] & kLegSwing);
    const float blend = smoothstep01(c->gait_blend);
    v.phase = wrap01(c->phase + blendPhase(L.offset_from[i], L.offset_to[i], blend));
    v.swing_progress = v.in_stance ? 0.0f : std::clamp(L.swing_progress[i], 0.0f, 1.0f);
    v.last_plan_rejected = L.rejected[i];
    return v;
}

struct Crowd::Impl {
    const world::GroundQuery& ground;
    CrowdSettings settings;
    CrowdTables tables;
    std::vector<Creature>& creatures = tables.creatures;
    tbb::enumerable_thread_specific<FrameScratch> scratch;
    std::vector<CreatureId> ids;
    std::vector<uint32_t> index_of;  // by id; kNone when removed
    std::unordered_map<uint64_t, std::shared_ptr<const CreatureModel>> models;
    vec3 camera_ws{0.0f};
    DebugDraw* draw = nullptr;
    MetricsAccumulator metrics;
    PlausibilityTracker plausibility;  // history and snapshot of the plausibility metrics
    StageTimes last, total;
    SeparationSnapshot separation;  // built at the start of each step
    bool separation_on = false;

    static constexpr uint32_t kNone = 0xFFFFFFFFu;

    Impl(const world::GroundQuery& g, const CrowdSettings& s) : ground(g), settings(s) {
        settings.ik_iterations = std::max(1, settings.ik_iterations);
        settings.block_size = std::max(1, settings.block_size);
        if (!std::isfinite(settings.separation_gain) || settings.separation_gain < 0.0f)
            settings.separation_gain = 0.0f;
    }

    Creature* find(CreatureId id) {
        if (id >= index_of.size() || index_of[id] == kNone) return nullptr;
        return &creatures[index_of[id]];
    }
    const Creature* find(CreatureId id) const {
        if (id >= index_of.size() || index_of[id] == kNone) return nullptr;
        return &creatures[index_of[id]];
    }

    void runBlock(size_t begin, size_t end, DebugDraw* dd) {
        MetricsBlock mb;
        std::array<uint64_t, kFrameStageCount> rays{};
        StageContext ctx;
        ctx.ground = &ground;
        ctx.settings = &settings;
        ctx.dt_s = dt;
        ctx.metrics = &mb;
        ctx.draw = dd;
        ctx.scratch = &scratch.local();
        ctx.separation = separation_on ? &separation : nullptr;
        FrameScratch& fs = *ctx.scratch;
        const Block block = makeBlock(tables, uint32_t(begin), uint32_t(end), fs.views);
        for (size_t i = begin; i < end; ++i) {
            Creature& c = creatures[i];
            const LegArrays& L = block.legsOf(uint32_t(i));
            const float dist = glm::length(L.body[0].position_ws - camera_ws);
            setCreatureLod(c, L, selectLod(settings.lod, c.lod, dist), ground);
            c.steering_ws = separation_on ? separation.steering(uint32_t(i), dt) : vec3(0.0f);
        }
        std::array<int64_t, kFrameStageCount> t{};
        for (size_t s = 0; s < kFrameStageCount; ++s) {
            Stopwatch w;
            ctx.rays = &rays[s];
            kFrameStages[s].run(block, ctx);
            t[s] = w.elapsedNs();
        }
        // Plausibility metrics: read each creature after its last stage.
        if (measurePlausibility())
            for (size_t i = begin; i < end; ++i)
                plausibility.measureCreature(i, creatures[i], block.legsOf(uint32_t(i)), dt, mb);
        metrics.merge(mb);
        for (size_t s = 0; s < kFrameStageCount; ++s) {
            stage_ns[s].fetch_add(t[s], std::memory_order_relaxed);
            stage_rays[s].fetch_add(rays[s], std::memory_order_relaxed);
        }
    }

    bool measurePlausibility() const {
        return settings.quality_metrics && settings.plausibility_metrics;
    }

    float dt = 0.0f;
    // Merged once per block; on their own cache line, away from the read-mostly fields.
    alignas(64) std::array<std::atomic<int64_t>, kFrameStageCount> stage_ns{};
    std::array<std::atomic<uint64_t>, kFrameStageCount> stage_rays{};
};

Crowd::Crowd(const world::GroundQuery& ground, const CrowdSettings& settings)
    : impl_(std::make_unique<Impl>(ground, settings)) {}

Crowd::~Crowd() = default;

Result<CreatureId> Crowd::spawn(const CreatureDesc& creature, const GaitDesc& gait,
                                const SpawnDesc& at) {
    if (Status s = validateCreature(creature); !s) return Error{"creature: " + s.error()};
    if (Status s = validateGait(gait, creature.legs.size()); !s) return Error{"gait: " + s.error()};
    if (!isFinite(at.position_ws)) return Error{"spawn.position_ws: must be finite"};
    if (!std::isfinite(at.heading_rad)) return Error{"spawn.heading_rad: must be finite"};
    if (!isFinite(at.up_ws) || !(glm::length(at.up_ws) > 1e-6f))
        return Error{"spawn.up_ws: must be a finite, non-zero vector"};
    Impl& im = *impl_;
    const uint64_t key = hashCreatureDesc(creature);
    auto it = im.models.find(key);
    if (it == im.models.end()) {
        auto model = buildCreatureModel(creature);
        if (!model) return Error{"creature: " + model.error()};
        it = im.models.emplace(key, std::move(model.value())).first;
    }
    const CreatureId id = CreatureId(im.index_of.size());
    if (im.creatures.size() == im.creatures.capacity())  // grows by a quarter, as the tables
        im.creatures.reserve(im.creatures.size() + im.creatures.size() / 4 + 1);
    Creature& c = im.creatures.emplace_back();
    c.model = it->second;
    c.id = id;
    c.seed = im.settings.seed * 0x9E3779B97F4A7C15ull + uint64_t(id) * 0xD1B54A32D192ED03ull + 1;
    im.tables.append(c);
    initCreature(c, im.tables.legs(c), gait, at, im.ground);
    im.index_of.push_back(uint32_t(im.creatures.size() - 1));
    im.ids.push_back(id);
    im.plausibility.add();
    return id;
}

void Crowd::remove(CreatureId id) {
    Impl& im = *impl_;
    if (!im.find(id)) return;
    const uint32_t idx = im.index_of[id];
    const uint32_t last = uint32_t(im.creatures.size() - 1);
    im.tables.remove(idx);
    if (idx != last) {
        im.ids[idx] = im.ids[last];
        im.index_of[im.ids[idx]] = idx;
    }
    im.ids.pop_back();
    im.plausibility.remove(idx, last);
    im.index_of[id] = Impl::kNone;
}

bool Crowd::contains(CreatureId id) const { return impl_->find(id) != nullptr; }

void Crowd::setGoal(CreatureId id, const vec3& goal_ws) {
    Creature* c = impl_->find(id);
    if (!c || !isFinite(goal_ws)) return;
    c->ctrl.goal_ws = goal_ws;
    c->ctrl.mode = DriveMode::kGoal;
}

void Crowd::setPath(CreatureId id, std::span<const vec3> waypoints_ws) {
    Creature* c = impl_->find(id);
    if (!c) return;
    c->path_ws.clear();
    for (const vec3& p : waypoints_ws)
        if (isFinite(p)) c->path_ws.push_back(p);
    c->ctrl.path_index = 0;
    c->ctrl.mode = c->path_ws.empty() ? DriveMode::kStand : DriveMode::kPath;
}

void Crowd::setDesiredVelocity(CreatureId id, const vec3& velocity_ws, float heading_rad) {
    Creature* c = impl_->find(id);
    if (!c) return;
    c->ctrl.desired_velocity_ws = isFinite(velocity_ws) ? velocity_ws : vec3(0.0f);
    if (std::isfinite(heading_rad)) c->ctrl.desired_heading_rad = wrapAngle(heading_rad);
    c->ctrl.mode = DriveMode::kVelocity;
}

void Crowd::stop(CreatureId id) {
    Creature* c = impl_->find(id);
    if (!c) return;
    c->ctrl.mode = DriveMode::kStand;
    c->ctrl.desired_velocity_ws = vec3(0.0f);
}

Status Crowd::setGait(CreatureId id, const GaitDesc& gait) {
    Creature* c = impl_->find(id);
    if (!c) return Error{"setGait: unknown creature id " + std::to_string(id)};
    if (Status s = validateGait(gait, c->legCount()); !s) return Error{"gait: " + s.error()};
    changeGait(*c, impl_->tables.legs(*c), gait);
    return {};
}

void Crowd::setCamera(const vec3& camera_ws) {
    if (isFinite(camera_ws)) impl_->camera_ws = camera_ws;
}

void Crowd::setDebugDraw(DebugDraw* draw) { impl_->draw = draw; }

void Crowd::drawDebug(DebugDraw& draw, const DebugDrawOptions& options) const {
    for (const Creature& c : impl_->creatures)
        drawCreature(c, impl_->tables.legs(c), draw, options);
}

Status Crowd::setCreature(CreatureId id, const CreatureDesc& creature) {
    Impl& im = *impl_;
    Creature* c = im.find(id);
    if (!c) return Error{"setCreature: unknown creature id " + std::to_string(id)};
    if (Status s = validateCreature(creature); !s) return Error{"creature: " + s.error()};
    const uint64_t key = hashCreatureDesc(creature);
    auto it = im.models.find(key);
    if (it == im.models.end()) {
        auto model = buildCreatureModel(creature);
        if (!model) return Error{"creature: " + model.error()};
        it = im.models.emplace(key, std::move(model.value())).first;
    }
    const CreatureModel& a = *c->model;
    const CreatureModel& b = *it->second;
    bool same = a.legs.size() == b.legs.size() && a.joint_count == b.joint_count &&
                a.bone_count == b.bone_count && a.segment_count == b.segment_count &&
                a.trail_capacity == b.trail_capacity;
    for (size_t i = 0; same && i < a.legs.size(); ++i)
        same = a.legs[i].bone_count == b.legs[i].bone_count &&
               a.legs[i].joint_begin == b.legs[i].joint_begin &&
               a.legs[i].bone_begin == b.legs[i].bone_begin &&
               a.legs[i].body_segment == b.legs[i].body_segment;
    if (!same)
        return Error{
            "creature: the leg structure differs (legs, segments per leg or body "
            "segments); remove the creature and spawn it again"};
    c->model = it->second;
    return {};
}

void Crowd::setLodSettings(const LodSettings& lod) {
    LodSettings l = lod;
    auto fix = [](float v, float lo) { return std::isfinite(v) ? std::max(v, lo) : lo; };
    l.full_m = fix(l.full_m, 0.0f);
    l.reduced_m = fix(l.reduced_m, l.full_m);
    l.coarse_m = fix(l.coarse_m, l.reduced_m);
    l.hysteresis_m = fix(l.hysteresis_m, 0.0f);
    impl_->settings.lod = l;
}

void Crowd::setIkIterations(int iterations) {
    impl_->settings.ik_iterations = std::clamp(iterations, 1, 1000);
}

void Crowd::setTrajectoryTests(bool on) { impl_->settings.trajectory_tests = on; }

void Crowd::step(float dt_s) {
    Impl& im = *impl_;
    Stopwatch wall;
    im.dt = std::isfinite(dt_s) ? std::clamp(dt_s, 1e-5f, 0.1f) : 1.0f / 60.0f;
    for (auto& s : im.stage_ns) s.store(0);
    for (auto& s : im.stage_rays) s.store(0);
    // Rows of removed creatures go once they are a fifth of the tables.
    if (5 * im.tables.dead_legs > im.tables.flags.size()) im.tables.compact();
    im.separation_on = im.settings.separation_gain > 0.0f && im.creatures.size() > 1;
    if (im.separation_on) im.separation.build(im.tables, im.settings.separation_gain, im.ground);
    const size_t n = im.creatures.size();
    // Blocks of block_size creatures, smaller for small crowds so that every worker gets
    // a few blocks (results never depend on the split).
    const size_t workers = size_t(std::max(
        1, std::min(
               int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)),
               tbb::this_task_arena::max_concurrency())));
    const size_t block = std::clamp(n / (4 * workers), size_t(1), size_t(im.settings.block_size));
    if (im.measurePlausibility()) im.plausibility.prepare(im.tables);
    if (im.draw) {
        for (size_t b = 0; b < n; b += block) im.runBlock(b, std::min(n, b + block), im.draw);
    } else {
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, n, block),
            [&](const tbb::blocked_range<size_t>& r) { im.runBlock(r.begin(), r.end(), nullptr); },
            tbb::simple_partitioner());
    }
    // Plausibility between creatures, over the poses this step left (read-only).
    if (im.measurePlausibility()) im.plausibility.measureCrowd(im.tables, im.metrics);
    StageTimes l;
    for (size_t s = 0; s < kFrameStageCount; ++s) {
        l.stage_ns[s] = im.stage_ns[s].load();
        l.stage_rays[s] = im.stage_rays[s].load();
        l.rays += l.stage_rays[s];
    }
    auto sum = [&](std::initializer_list<const char*> names) {
        int64_t ns = 0;
        for (size_t s = 0; s < kFrameStageCount; ++s)
            for (const char* name : names)
                if (std::string_view(kFrameStages[s].name) == name) ns += l.stage_ns[s];
        return ns;
    };
    l.controller_ns = sum({"controller"});
    l.gait_ns = sum({"gait", "support"});
    l.planner_ns = sum({"hazards", "planner", "swing"});
    l.pelvis_ns = sum({"pelvis"});
    l.ik_ns = sum({"legs", "recovery", "ground", "metrics"});
    l.step_ns = wall.elapsedNs();
    l.steps = 1;
    im.last = l;
    StageTimes& t = im.total;
    t.controller_ns += l.controller_ns;
    t.gait_ns += l.gait_ns;
    t.planner_ns += l.planner_ns;
    t.pelvis_ns += l.pelvis_ns;
    t.ik_ns += l.ik_ns;
    t.rays += l.rays;
    t.step_ns += l.step_ns;
    t.steps += 1;
    for (size_t s = 0; s < kFrameStageCount; ++s) {
        t.stage_ns[s] += l.stage_ns[s];
        t.stage_rays[s] += l.stage_rays[s];
    }
}

size_t Crowd::size() const { return impl_->creatures.size(); }

std::span<const CreatureId> Crowd::ids() const { return impl_->ids; }

PoseView Crowd::pose(CreatureId id) const {
    PoseView v;
    const Creature* c = impl_->find(id);
    if (!c) return v;
    v.body = std::span<const BodyTransform>(impl_->tables.legs(*c).body, c->model->segment_count);
    v.leg_count = c->legCount();
    v.lod = c->lod;
    v.duty_factor = c->duty;
    v.tempo_hz = c->tempo_hz;
    v.velocity_ws = c->ctrl.velocity_ws;
    v.creature_ = c;
    v.tables_ = &impl_->tables;
    return v;
}

// --- Read-only access for exporters (glTF recording) ---
const CreatureDesc* Crowd::description(CreatureId id) const {
    const Creature* c = impl_->find(id);
    return c ? &c->model->desc : nullptr;
}
// --- end of exporter access ---

vec3 Crowd::position(CreatureId id) const {
    const Creature* c = impl_->find(id);
    return c ? impl_->tables.legs(*c).body[0].position_ws : vec3(0.0f);
}

float Crowd::heading(CreatureId id) const {
    const Creature* c = impl_->find(id);
    return c ? c->ctrl.heading_rad : 0.0f;
}

uint64_t Crowd::stepsTaken(CreatureId id) const {
    const Creature* c = impl_->find(id);
    return c ? c->steps : 0;
}

bool Crowd::walkTarget(CreatureId id, vec3* target_ws) const {
    const Creature* c = impl_->find(id);
    if (!c || !target_ws) return false;
    if (c->ctrl.mode == DriveMode::kGoal) {
        *target_ws = c->ctrl.goal_ws;
        return true;
    }
    if (c->ctrl.mode == DriveMode::kPath && !c->path_ws.empty()) {
        *target_ws = c->path_ws.back();
        return true;
    }
    return false;
}

Metrics Crowd::metrics() const { return impl_->metrics.snapshot(); }
void Crowd::resetMetrics() { impl_->metrics.reset(); }
StageTimes Crowd::lastStageTimes() const { return impl_->last; }
StageTimes Crowd::totalStageTimes() const { return impl_->total; }

uint64_t Crowd::poseHash() const {
    const Impl& im = *impl_;
    std::vector<size_t> order(im.creatures.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return im.creatures[a].id < im.creatures[b].id; });
    Hasher h;
    for (size_t i : order) hashCreature(im.creatures[i], im.tables.legs(im.creatures[i]), h);
    return h.digest();
}

size_t Crowd::stateBytes() const {
    const Impl& im = *impl_;
    size_t b = sizeof(Impl) + im.tables.bytes() + im.ids.capacity() * sizeof(CreatureId) +
               im.index_of.capacity() * sizeof(uint32_t) + im.separation.bytes();
    for (const auto& [key, m] : im.models) b += m->bytes();
    return b + im.plausibility.bytes();
}

const CrowdSettings& Crowd::settings() const { return impl_->settings; }

}  // namespace tarsus::loco
