#include "demo_app.h"

#include <imgui.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <ctime>
#include <cstdio>
#include <filesystem>

#include "tarsus/core/log.h"
#include "tarsus/core/rng.h"
#include "tarsus/core/timer.h"
#include "tarsus/render/screenshot.h"

namespace tarsus::demo {
namespace {

constexpr float kFixedDt = 1.0f / 60.0f;
// Simulation steps: at most 1/30 s each and 4 per frame, so a slow frame (4 fps under a
// software renderer) still advances the simulation by real time up to 4/30 s.
constexpr double kMaxStep = 1.0 / 30.0;
constexpr int kMaxStepsPerFrame = 4;
constexpr double kHistorySeconds = 4.0;  // the gait diagram's window of simulated time
constexpr size_t kLogLines = 200;

}  // namespace

DemoApp::~DemoApp() {
    saveLayoutIfNeeded(true);
    // A recording still running is written, not lost.
    if (recorder_.recording()) {
        auto st = recorder_.stop();
        if (st.ok())
            logInfo("tarsus-demo: saved " + st->path);
        else
            logWarning("tarsus-demo: record: " + st.error());
    }
    // GL objects go before the context.
    renderer_.reset();
    window_.reset();
}

Result<std::unique_ptr<DemoApp>> DemoApp::create(const DemoOptions& options, int* exit_code) {
    std::unique_ptr<DemoApp> app(new DemoApp());
    app->options_ = options;
    *exit_code = 2;
    Status st = app->loadScene();
    if (!st) return Error{st.error()};
    for (const apps::SpawnArg& a : options.spawns) {
        std::string error;
        const int s = app->speciesIndex(a.name, &error);
        if (s < 0) return Error{"--spawn " + a.text + ": " + error};
        if (Status sp = app->spawnMany(s, app->camera_.target_ws, a.count); !sp)
            return Error{"--spawn " + a.text + ": " + sp.error()};
    }
    const auto ids = app->crowd_->ids();
    if (options.select >= 0) {
        if (size_t(options.select) >= ids.size())
            return Error{"--select " + std::to_string(options.select) + ": only " +
                         std::to_string(ids.size()) + " creatures in the scene"};
        app->select(ids[size_t(options.select)]);
        app->follow_ = true;
        app->frameSelected();
    }
    app->show_[size_t(Panel::kToolbar)] = true;
    app->show_[size_t(Panel::kStats)] = true;
    app->show_[size_t(Panel::kSpawn)] = true;
    app->show_[size_t(Panel::kGait)] = true;
    app->show_[size_t(Panel::kInspector)] = false;
    app->show_[size_t(Panel::kObstacles)] = false;
    app->show_[size_t(Panel::kDiagram)] = true;
    app->show_[size_t(Panel::kLog)] = true;

    *exit_code = 1;
    render::WindowSettings ws;
    ws.width_px = options.width;
    ws.height_px = options.height;
    ws.title = "tarsus demo";
    ws.vsync = options.frames <= 0;
    auto win = render::Window::create(ws);
    if (!win) return Error{win.error()};
    app->window_ = std::move(win).value();
    auto r = render::Renderer::create();
    if (!r) return Error{r.error()};
    app->renderer_ = std::move(r).value();
    const auto& tm = app->terrain_mesh_;
    std::vector<uint32_t> idx;
    idx.reserve(tm.triangles.size() * 3);
    for (const auto& t : tm.triangles) idx.insert(idx.end(), t.begin(), t.end());
    app->renderer_->setTerrain(tm.positions, tm.normals, idx);
    if (app->window_->hasImGui()) {
        app->registerSettingsHandler();
        app->loadLayout();
    }
    // --panel opens (after the kept layout, which may have closed it).
    for (size_t p = 0; p < kPanelCount; ++p)
        for (const std::string& name : options.panels)
            if (name == panelOption(Panel(p))) app->show_[p] = true;
    app->keepCameraAboveGround();
    return app;
}

float DemoApp::span(int s) const {
    if (s < 0 || size_t(s) >= species_.size()) return 0.1f;
    float r = 0.05f;
    for (const auto& leg : species_[size_t(s)].creature.legs)
        r = std::max(r, glm::length(leg.rest_foot_bs));
    return r;
}

DemoCreature* DemoApp::creature(loco::CreatureId id) {
    if (id == loco::kNoCreature || id >= creatures_.size() || !creatures_[id].alive) return nullptr;
    return &creatures_[id];
}

void DemoApp::log(const std::string& line) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "[%7.2f s] ", sim_time_s_);
    log_.push_back(stamp + line);
    while (log_.size() > kLogLines) log_.pop_front();
}

int DemoApp::speciesIndex(const std::string& name, std::string* error) {
    for (size_t i = 0; i < species_.size(); ++i)
        if (species_[i].creature.name == name || species_[i].creature_path == name) return int(i);
    Status st = loadSpecies(name);
    if (!st) {
        if (error) *error = st.error();
        return -1;
    }
    return int(species_.size()) - 1;
}

Result<loco::CreatureId> DemoApp::spawnOne(int s, const vec3& at_ws, float heading) {
    loco::SpawnDesc sd;
    sd.position_ws = at_ws;
    sd.heading_rad = heading;
    auto id = crowd_->spawn(species_[size_t(s)].creature, species_[size_t(s)].gait, sd);
    if (!id) return Error{id.error()};
    if (creatures_.size() <= *id) creatures_.resize(*id + 1);
    DemoCreature& dc = creatures_[*id];
    dc = DemoCreature{};
    dc.alive = true;
    dc.species = s;
    dc.gait = species_[size_t(s)].gait;
    return id;
}

Status DemoApp::spawnMany(int s, const vec3& center_ws, int count) {
    // A sunflower spiral around the point, spaced by the creature's size.
    const float spacing = 2.2f * span(s);
    Rng rng(options_.seed + crowd_->size());
    for (int i = 0; i < count; ++i) {
        const float r = spacing * std::sqrt(float(i));
        const float a = float(i) * 2.39996323f;
        vec3 p = center_ws + vec3(std::cos(a) * r, 0.0f, std::sin(a) * r);
        const world::RayHit h = world_->groundBelow(p, vec3(0, 1, 0), 50.0f, 100.0f);
        if (h.hit) p = h.point_ws;
        auto id = spawnOne(s, p, rng.uniform(-kPi, kPi));
        if (!id) return Error{id.error()};
    }
    return {};
}

void DemoApp::removeCreature(loco::CreatureId id) {
    if (!creature(id)) return;
    crowd_->remove(id);
    creatures_[id].alive = false;
    if (selected_ == id) select(loco::kNoCreature);
    if (hovered_ == id) hovered_ = loco::kNoCreature;
}

void DemoApp::removeAll() {
    std::vector<loco::CreatureId> ids(crowd_->ids().begin(), crowd_->ids().end());
    for (auto id : ids) removeCreature(id);
}

void DemoApp::setGoal(loco::CreatureId id, const vec3& goal_ws) {
    DemoCreature* dc = creature(id);
    if (!dc) return;
    crowd_->setGoal(id, goal_ws);
    dc->goal_ws = goal_ws;
    dc->path_ws.clear();
    dc->driving = false;
}

void DemoApp::advance(float wall_dt_s) {
    wall_time_s_ += double(wall_dt_s);
    if (options_.frames > 0) {
        // Headless: a fixed step per frame (deterministic screenshots).
        if (!paused_ || step_once_) simulate(kFixedDt);
        step_once_ = false;
    } else if (step_once_) {
        simulate(kFixedDt);
        step_once_ = false;
        sim_debt_s_ = 0.0;
    } else if (!paused_) {
        sim_debt_s_ += double(wall_dt_s) * double(time_scale_);
        int steps = 0;
        while (sim_debt_s_ > 1e-6 && steps < kMaxStepsPerFrame) {
            const double dt = std::min(sim_debt_s_, kMaxStep);
            simulate(float(dt));
            sim_debt_s_ -= dt;
            ++steps;
        }
        // What could not be run is dropped: the simulation runs slower than asked (the
        // stats show the ratio) rather than ever further behind.
        sim_debt_s_ = 0.0;
    }
    time_samples_.emplace_back(wall_time_s_, sim_time_s_);
    while (time_samples_.size() > 2 && time_samples_.front().first < wall_time_s_ - 2.0)
        time_samples_.pop_front();
}

void DemoApp::simulate(float dt_s) {
    Stopwatch sw;
    sim_time_s_ += dt_s;
    world_->update(float(sim_time_s_));
    // Obstacles whose motion is switched off (or that were dragged) keep their pose.
    for (auto& o : obstacles_)
        if (!o.motion_enabled) (void)world_->setTransform(o.geometry_id, o.frozen_pose_ws);
    world_->commit();
    crowd_->setCamera(camera_.eye());
    // Candidate footprints only exist while planning: collect them during the step
    // (which then runs serially).
    crowd_->setDebugDraw(draw_candidates_ ? &debug_ : nullptr);
    crowd_->step(dt_s);
    if (recorder_.recording()) recorder_.recordFrame(*crowd_, sim_time_s_, world_.get());
    recordGaitHistory();
    sim_ms_ = sw.elapsedMs();
}

void DemoApp::toggleRecording() {
    if (!recorder_.recording()) {
        // A new file in the working folder, named by the time it started.
        char name[64];
        const std::time_t now = std::time(nullptr);
        std::strftime(name, sizeof name, "walk-%Y%m%d-%H%M%S.glb", std::localtime(&now));
        recorder_.start(name);
        log(std::string("recording to ") + name);
        return;
    }
    auto st = recorder_.stop();
    if (st.ok())
        log("saved " + st->path + " (" + std::to_string(st->frames) + " frames, " +
            std::to_string(st->creatures) + " creatures)");
    else
        log("record: " + st.error());
}

void DemoApp::recordGaitHistory() {
    if (!creature(selected_) || !crowd_->contains(selected_)) return;
    const loco::PoseView pv = crowd_->pose(selected_);
    std::vector<uint8_t> row(pv.leg_count);
    for (size_t i = 0; i < pv.leg_count; ++i) row[i] = pv.leg(i).in_stance ? 1 : 0;
    gait_history_.emplace_back(sim_time_s_, std::move(row));
    while (!gait_history_.empty() && gait_history_.front().first < sim_time_s_ - kHistorySeconds)
        gait_history_.pop_front();
}

Status DemoApp::run() {
    const bool headless = options_.frames > 0;
    int frame = 0;
    double last = window_->time();
    while (!window_->shouldClose()) {
        window_->beginFrame();
        const double now = window_->time();
        const float frame_dt = headless ? kFixedDt : float(std::clamp(now - last, 0.0, 1.0));
        last = now;
        frame_times_.push_back(now);
        while (frame_times_.size() > 2 && frame_times_.front() < now - 1.0)
            frame_times_.pop_front();
        items_.clear();
        if (window_->hasImGui()) {
            handleKeys();
            handleMouse();
        }
        handleDriving(frame_dt);
        advance(frame_dt);
        Stopwatch rw;
        drawScene();
        drawUi();
        window_->renderUi();
        render_ms_ = rw.elapsedMs();
        if (window_->hasImGui()) {
            saveLayoutIfNeeded(false);
            dumpUi();
        }
        ++frame;
        if (headless && frame >= options_.frames) {
            if (!options_.screenshot.empty()) {
                const render::Image img = render::readBackBuffer(window_->framebufferWidth(),
                                                                 window_->framebufferHeight());
                Status st = render::savePng(options_.screenshot, img);
                if (!st) return st;
            }
            break;
        }
        window_->swap();
    }
    return {};
}

}  // namespace tarsus::demo
