#include "demo_app.h"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_stdlib.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>

#include "demo_scene.h"
#include "tarsus/core/log.h"
#include "tarsus/core/rng.h"
#include "tarsus/core/timer.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/gait_file.h"
#include "tarsus/render/screenshot.h"
#include "tarsus/world/mesh_io.h"

namespace tarsus::demo {
namespace {

constexpr float kFixedDt = 1.0f / 60.0f;
constexpr size_t kHistoryFrames = 240;  // 4 s of gait diagram at 60 Hz
// The selection ring: unlit pure magenta, drawn on top, which the smoke test looks for.
constexpr Color kSelectionColor = rgba(255, 0, 255);

Color scaleColor(Color c, float f) {
    auto ch = [&](int shift) {
        return uint8_t(std::clamp(float((c >> shift) & 0xFF) * f, 0.0f, 255.0f));
    };
    return rgba(ch(0), ch(8), ch(16), uint8_t(c >> 24));
}

Color lodColor(loco::LodLevel l) {
    switch (l) {
        case loco::LodLevel::kFull: return rgba(60, 200, 80);
        case loco::LodLevel::kReduced: return rgba(230, 200, 40);
        case loco::LodLevel::kCoarse: return rgba(230, 110, 30);
        case loco::LodLevel::kOffscreen: return rgba(120, 120, 120);
    }
    return rgba(255, 255, 255);
}

mat4 bodyMatrix(const loco::BodyTransform& t) {
    return glm::translate(mat4(1.0f), t.position_ws) * glm::mat4_cast(t.orientation_ws);
}

}  // namespace

DemoApp::~DemoApp() {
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
        const int s = app->speciesIndex(a.name);
        if (s < 0) return Error{"--spawn " + a.text + ": " + app->status_line_};
        app->spawnMany(s, app->camera_.target_ws, a.count);
    }
    const auto ids = app->crowd_->ids();
    if (options.select >= 0) {
        if (size_t(options.select) >= ids.size())
            return Error{"--select " + std::to_string(options.select) + ": only " +
                         std::to_string(ids.size()) + " creatures in the scene"};
        app->select(ids[size_t(options.select)]);
        app->follow_ = true;
        // Frame the selected creature: a few body lengths away.
        const auto& c = app->species_[size_t(app->species_of_[app->selected_])].creature;
        float span = 0.05f;
        for (const auto& leg : c.legs) span = std::max(span, glm::length(leg.rest_foot_bs));
        app->camera_.target_ws = app->crowd_->position(app->selected_);
        app->camera_.distance_m = 9.0f * span;
    }
    if (options.panel == "gait") app->show_gait_panel_ = true;
    if (options.panel == "obstacles") app->show_obstacles_panel_ = true;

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
    return app;
}

int DemoApp::speciesIndex(const std::string& name) {
    for (size_t i = 0; i < species_.size(); ++i)
        if (species_[i].creature.name == name || species_[i].creature_path == name) return int(i);
    Status st = loadSpecies(name);
    if (!st) {
        status_line_ = st.error();
        return -1;
    }
    return int(species_.size()) - 1;
}

Status DemoApp::loadSpecies(const std::string& name_or_path) {
    auto loaded = loadSpeciesFiles(name_or_path, options_.assets_dir, "");
    if (!loaded) return Error{loaded.error()};
    species_.push_back(std::move(loaded).value());
    return {};
}

Result<loco::CreatureId> DemoApp::spawnOne(int s, const vec3& at_ws, float heading) {
    loco::SpawnDesc sd;
    sd.position_ws = at_ws;
    sd.heading_rad = heading;
    auto id = crowd_->spawn(species_[size_t(s)].creature, species_[size_t(s)].gait, sd);
    if (!id) return Error{id.error()};
    if (species_of_.size() <= *id) species_of_.resize(*id + 1, -1);
    species_of_[*id] = s;
    return id;
}

void DemoApp::spawnMany(int s, const vec3& center_ws, int count) {
    // A sunflower spiral around the point, spaced by the creature's size.
    const auto& c = species_[size_t(s)].creature;
    float span = 0.1f;
    for (const auto& leg : c.legs) span = std::max(span, glm::length(leg.rest_foot_bs));
    const float spacing = 2.2f * span;
    Rng rng(options_.seed + crowd_->size());
    for (int i = 0; i < count; ++i) {
        const float r = spacing * std::sqrt(float(i));
        const float a = float(i) * 2.39996323f;
        vec3 p = center_ws + vec3(std::cos(a) * r, 0.0f, std::sin(a) * r);
        const world::RayHit h = world_->groundBelow(p, vec3(0, 1, 0), 50.0f, 100.0f);
        if (h.hit) p = h.point_ws;
        auto id = spawnOne(s, p, rng.uniform(-kPi, kPi));
        if (!id) {
            status_line_ = id.error();
            return;
        }
    }
    status_line_ = "spawned " + std::to_string(count) + " " + c.name;
}

void DemoApp::select(loco::CreatureId id) {
    selected_ = id;
    gait_history_.clear();
    driving_ = false;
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
    recordGaitHistory();
    sim_ms_ = sw.elapsedMs();
}

void DemoApp::recordGaitHistory() {
    if (selected_ == loco::kNoCreature || !crowd_->contains(selected_)) return;
    const loco::PoseView pv = crowd_->pose(selected_);
    std::vector<uint8_t> row(pv.leg_count);
    for (size_t i = 0; i < pv.leg_count; ++i) row[i] = pv.leg(i).in_stance ? 1 : 0;
    gait_history_.push_back(std::move(row));
    while (gait_history_.size() > kHistoryFrames) gait_history_.pop_front();
}

std::optional<world::RayHit> DemoApp::pickTerrain(float x, float y) const {
    const render::PickRay pr = render::pickRay(camera_, x, y, float(window_->framebufferWidth()),
                                               float(window_->framebufferHeight()));
    world::Ray r;
    r.origin_ws = pr.origin_ws;
    r.direction_ws = pr.direction_ws;
    r.t_max_m = 5000.0f;
    const world::RayHit h = world_->raycast(r);
    if (!h.hit) return std::nullopt;
    return h;
}

loco::CreatureId DemoApp::pickCreature(float x, float y) const {
    const render::PickRay pr = render::pickRay(camera_, x, y, float(window_->framebufferWidth()),
                                               float(window_->framebufferHeight()));
    loco::CreatureId best = loco::kNoCreature;
    float best_d = 1e30f;
    for (loco::CreatureId id : crowd_->ids()) {
        const vec3 p = crowd_->position(id);
        const float t = std::max(0.0f, glm::dot(p - pr.origin_ws, pr.direction_ws));
        const float d = glm::length(pr.origin_ws + pr.direction_ws * t - p);
        const auto& c = species_[size_t(species_of_[id])].creature;
        float span = 0.05f;
        for (const auto& leg : c.legs) span = std::max(span, glm::length(leg.rest_foot_bs));
        if (d < span && t < best_d) {
            best_d = t;
            best = id;
        }
    }
    return best;
}

void DemoApp::handleInput(float dt_s) {
    ImGuiIO& io = ImGui::GetIO();
    const float w = float(window_->framebufferWidth()), h = float(window_->framebufferHeight());
    if (!io.WantCaptureMouse) {
        if (io.MouseDown[1]) camera_.orbit(-io.MouseDelta.x * 0.006f, io.MouseDelta.y * 0.006f);
        if (io.MouseDown[2] || (io.MouseDown[0] && io.KeyShift))
            camera_.pan(io.MouseDelta.x, io.MouseDelta.y, h);
        if (io.MouseWheel != 0.0f) camera_.zoom(std::pow(0.88f, io.MouseWheel));
        const vec2 m(io.MousePos.x * io.DisplayFramebufferScale.x,
                     io.MousePos.y * io.DisplayFramebufferScale.y);
        if (ImGui::IsMouseClicked(0) && !io.KeyShift) {
            if (click_mode_ == ClickMode::kDrag) {
                // Start dragging the obstacle under the cursor.
                if (auto hit = pickTerrain(m.x, m.y)) {
                    dragged_obstacle_ = -1;
                    for (size_t i = 0; i < obstacles_.size(); ++i)
                        if (obstacles_[i].geometry_id == hit->geometry_id)
                            dragged_obstacle_ = int(i);
                }
            } else if (click_mode_ == ClickMode::kSelect) {
                const loco::CreatureId id = pickCreature(m.x, m.y);
                if (id != loco::kNoCreature) {
                    select(id);
                } else if (selected_ != loco::kNoCreature) {
                    if (auto hit = pickTerrain(m.x, m.y)) {
                        crowd_->setGoal(selected_, hit->point_ws);
                        driving_ = false;
                        status_line_ = "goal set";
                    }
                }
            } else if (auto hit = pickTerrain(m.x, m.y)) {
                if (click_mode_ == ClickMode::kSpawn) {
                    spawnMany(spawn_species_, hit->point_ws, spawn_count_);
                } else if (click_mode_ == ClickMode::kGoal) {
                    for (loco::CreatureId id : crowd_->ids()) crowd_->setGoal(id, hit->point_ws);
                    status_line_ = "goal set for every creature";
                } else if (click_mode_ == ClickMode::kCrate) {
                    world::ObstacleDesc d;
                    d.shape = world::ObstacleShape::kBox;
                    // Sized for the creature chosen in the spawn panel.
                    float span = 0.1f;
                    if (!species_.empty())
                        for (const auto& leg : species_[size_t(spawn_species_)].creature.legs)
                            span = std::max(span, glm::length(leg.rest_foot_bs));
                    d.half_extents_m = vec3(0.6f, 0.2f, 0.6f) * span;
                    d.tag = crate_forbidden_ ? world::SurfaceTag::kForbidden
                                             : world::SurfaceTag::kWalkable;
                    d.pose_ws = glm::translate(mat4(1.0f), hit->point_ws + vec3(0, d.half_extents_m.y, 0));
                    d.motion.kind = world::MotionKind::kUser;  // draggable
                    auto id = world_->addObstacle(d);
                    if (id) {
                        obstacles_.push_back({*id, d, true, d.pose_ws});
                        world_->commit();
                        status_line_ =
                            crate_forbidden_ ? "forbidden crate added" : "walkable crate added";
                    } else {
                        status_line_ = id.error();
                    }
                }
            }
        }
        if (dragged_obstacle_ >= 0 && io.MouseDown[0]) {
            // Move the obstacle's origin over the terrain point under the cursor, ignoring
            // the obstacle itself by casting from above the terrain.
            DemoObstacle& o = obstacles_[size_t(dragged_obstacle_)];
            const render::PickRay pr = render::pickRay(camera_, m.x, m.y, w, h);
            const float y0 = world_->geometryTransform(o.geometry_id)[3].y;
            if (std::abs(pr.direction_ws.y) > 1e-4f) {
                const float t = (y0 - pr.origin_ws.y) / pr.direction_ws.y;
                if (t > 0.0f) {
                    const vec3 p = pr.origin_ws + pr.direction_ws * t;
                    o.frozen_pose_ws = world_->geometryTransform(o.geometry_id);
                    o.frozen_pose_ws[3] = vec4(p.x, o.frozen_pose_ws[3].y, p.z, 1.0f);
                    o.motion_enabled = false;
                    if (Status st = world_->setTransform(o.geometry_id, o.frozen_pose_ws); !st)
                        status_line_ = st.error();
                    world_->commit();
                }
            }
        }
        if (!io.MouseDown[0]) dragged_obstacle_ = -1;
    }
    if (!io.WantCaptureKeyboard) {
        if (ImGui::IsKeyPressed(GLFW_KEY_SPACE)) paused_ = !paused_;
        if (ImGui::IsKeyPressed(GLFW_KEY_N)) step_once_ = true;
        if (ImGui::IsKeyPressed(GLFW_KEY_F)) follow_ = !follow_;
        if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE)) select(loco::kNoCreature);
        if (ImGui::IsKeyPressed(GLFW_KEY_DELETE) && selected_ != loco::kNoCreature) {
            crowd_->remove(selected_);
            select(loco::kNoCreature);
        }
        if (selected_ != loco::kNoCreature && crowd_->contains(selected_)) {
            GLFWwindow* win = window_->handle();
            auto down = [&](int k) { return glfwGetKey(win, k) == GLFW_PRESS; };
            const float fwd = float(down(GLFW_KEY_W) || down(GLFW_KEY_UP)) -
                              float(down(GLFW_KEY_S) || down(GLFW_KEY_DOWN));
            const float turn = float(down(GLFW_KEY_A) || down(GLFW_KEY_LEFT)) -
                               float(down(GLFW_KEY_D) || down(GLFW_KEY_RIGHT));
            const float strafe = float(down(GLFW_KEY_E)) - float(down(GLFW_KEY_Q));
            if (fwd != 0.0f || turn != 0.0f || strafe != 0.0f) {
                const auto& c = species_[size_t(species_of_[selected_])].creature;
                const loco::PoseView pv = crowd_->pose(selected_);
                const quat q = pv.body[0].orientation_ws;
                const vec3 forward = q * vec3(0, 0, 1), right = q * vec3(1, 0, 0);
                const float heading =
                    crowd_->heading(selected_) + turn * c.limits.max_turn_rate_radps * dt_s * 4.0f;
                const vec3 v = (forward * fwd + right * strafe) * c.limits.max_speed_mps;
                crowd_->setDesiredVelocity(selected_, v, heading);
                driving_ = true;
            } else if (driving_) {
                crowd_->stop(selected_);
                driving_ = false;
            }
        }
    }
    if (follow_ && selected_ != loco::kNoCreature && crowd_->contains(selected_))
        camera_.follow(crowd_->position(selected_), dt_s);
}

void DemoApp::drawScene() {
    const int w = window_->framebufferWidth(), h = window_->framebufferHeight();
    renderer_->beginFrame(camera_, w, h, vec3(0.62f, 0.72f, 0.82f));
    renderer_->drawTerrain();

    capsules_.clear();
    ellipsoids_.clear();
    boxes_.clear();
    for (const DemoObstacle& o : obstacles_) {
        const mat4 m = world_->geometryTransform(o.geometry_id);
        const Color col =
            o.desc.tag == world::SurfaceTag::kForbidden ? rgba(200, 50, 40) : rgba(190, 150, 90);
        switch (o.desc.shape) {
            case world::ObstacleShape::kBox:
                boxes_.push_back({glm::scale(m, o.desc.half_extents_m), col});
                break;
            case world::ObstacleShape::kSphere:
                ellipsoids_.push_back({glm::scale(m, vec3(o.desc.radius_m)), col});
                break;
            case world::ObstacleShape::kCapsule:
                capsules_.push_back({vec3(m * vec4(0, -o.desc.half_height_m, 0, 1)),
                                     o.desc.radius_m, vec3(m * vec4(0, o.desc.half_height_m, 0, 1)),
                                     col});
                break;
            case world::ObstacleShape::kMesh: {
                const world::Bounds b = o.desc.mesh.bounds();
                if (b.empty()) break;
                const mat4 bm = glm::scale(glm::translate(m, (b.min_ws + b.max_ws) * 0.5f),
                                           (b.max_ws - b.min_ws) * 0.5f);
                boxes_.push_back({bm, col});
                break;
            }
        }
    }

    for (loco::CreatureId id : crowd_->ids()) {
        const loco::PoseView pv = crowd_->pose(id);
        if (pv.body.empty()) continue;
        const auto& c = species_[size_t(species_of_[id])].creature;
        Color body = color_lod_ ? lodColor(pv.lod) : Color(c.body.color_rgba);
        if (id == selected_) body = scaleColor(body, 1.5f);
        const Color leg_col = scaleColor(body, 0.75f);
        for (const auto& part : c.body.parts) {
            const size_t seg = std::min<size_t>(part.body_segment, pv.body.size() - 1);
            const mat4 m =
                glm::scale(glm::translate(bodyMatrix(pv.body[seg]), part.center_bs), part.radii_m);
            ellipsoids_.push_back({m, body});
        }
        for (size_t i = 0; i < pv.leg_count && i < c.legs.size(); ++i) {
            const loco::LegPoseView leg = pv.leg(i);
            for (size_t b = 0; b + 1 < leg.joints_ws.size(); ++b) {
                const float r =
                    b < c.legs[i].segments.size() ? c.legs[i].segments[b].radius_m : 0.01f;
                capsules_.push_back({leg.joints_ws[b], r, leg.joints_ws[b + 1], leg_col});
            }
        }
    }
    renderer_->drawBoxes(boxes_);
    renderer_->drawEllipsoids(ellipsoids_);
    renderer_->drawCapsules(capsules_);

    if (draw_chosen_ || draw_support_ || color_lod_)
        crowd_->drawDebug(debug_, loco::DebugDrawOptions{color_lod_, draw_support_, draw_chosen_});
    debug_.flush(*renderer_, camera_, w, h);
    if (selected_ != loco::kNoCreature && crowd_->contains(selected_)) {
        const vec3 p = crowd_->position(selected_);
        const auto& c = species_[size_t(species_of_[selected_])].creature;
        float span = 0.05f;
        for (const auto& leg : c.legs) span = std::max(span, glm::length(leg.rest_foot_bs));
        const world::RayHit g = world_->groundBelow(p, vec3(0, 1, 0), 1.0f, 10.0f);
        const vec3 base = g.hit ? g.point_ws + vec3(0, 0.01f, 0) : p;
        for (int k = 0; k < 32; ++k) {
            const float a0 = float(k) * kTwoPi / 32, a1 = float(k + 1) * kTwoPi / 32;
            debug_.line(base + span * 1.2f * vec3(std::cos(a0), 0, std::sin(a0)),
                        base + span * 1.2f * vec3(std::cos(a1), 0, std::sin(a1)), kSelectionColor);
        }
        debug_.flush(*renderer_, camera_, w, h, /*x_ray=*/true);
    }
}

Status DemoApp::run() {
    const bool headless = options_.frames > 0;
    int frame = 0;
    double last = window_->time();
    while (!window_->shouldClose()) {
        window_->beginFrame();
        const double now = window_->time();
        const float frame_dt = float(std::clamp(now - last, 0.0, 0.1));
        last = now;
        handleInput(headless ? kFixedDt : frame_dt);
        const float dt = headless ? kFixedDt : std::max(frame_dt, 1e-4f);
        if (!paused_ || step_once_) {
            simulate(step_once_ ? kFixedDt : std::min(dt * time_scale_, 0.1f));
            step_once_ = false;
        }
        Stopwatch rw;
        drawScene();
        drawUi();
        window_->renderUi();
        render_ms_ = rw.elapsedMs();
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
