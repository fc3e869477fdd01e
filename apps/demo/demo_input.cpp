// Input: key presses as events (every tap counted once, auto-repeat ignored), the
// left-click modes (select, spawn, set goal, drag obstacle, add crate), picking, hover,
// keyboard driving, and the camera (orbit, pan, zoom to the cursor, frame the selection,
// never below the ground).
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>

#include "demo_app.h"

namespace tarsus::demo {
namespace {

// The eye stays this high above the ground under it, as a fraction of the distance to
// the target (at least 5 cm).
constexpr float kEyeClearance = 0.04f;

const char* modeName(ClickMode m) {
    switch (m) {
        case ClickMode::kSelect: return "select";
        case ClickMode::kSpawn: return "spawn";
        case ClickMode::kGoal: return "set goal";
        case ClickMode::kDrag: return "drag obstacle";
        case ClickMode::kCrate: return "add crate";
    }
    return "?";
}

}  // namespace

void DemoApp::select(loco::CreatureId id) {
    if (id != selected_) gait_history_.clear();
    selected_ = id;
    pending_edit_.reset();
}

void DemoApp::handleKeys() {
    const ImGuiIO& io = ImGui::GetIO();
    for (const render::KeyEvent& e : window_->keyEvents()) {
        // Presses only: a held key's auto-repeat and its release change nothing.
        if (e.action != GLFW_PRESS) continue;
        const bool ctrl = (e.mods & GLFW_MOD_CONTROL) != 0;
        // Undo / redo work unless a text field has the keyboard.
        if (ctrl && !io.WantTextInput) {
            if (e.key == GLFW_KEY_Q)
                window_->requestClose();
            else if (e.key == GLFW_KEY_Z && (e.mods & GLFW_MOD_SHIFT))
                redo();
            else if (e.key == GLFW_KEY_Z)
                undo();
            else if (e.key == GLFW_KEY_Y)
                redo();
            ++key_presses_;
            continue;
        }
        if (io.WantCaptureKeyboard) continue;
        ++key_presses_;
        switch (e.key) {
            case GLFW_KEY_SPACE:
                paused_ = !paused_;
                ++pause_toggles_;
                break;
            case GLFW_KEY_N: step_once_ = true; break;
            case GLFW_KEY_F: frameSelected(); break;
            case GLFW_KEY_C: follow_ = !follow_; break;
            case GLFW_KEY_ESCAPE:
                if (click_mode_ != ClickMode::kSelect)
                    click_mode_ = ClickMode::kSelect;
                else
                    select(loco::kNoCreature);
                break;
            case GLFW_KEY_DELETE: removeCreature(selected_); break;
            case GLFW_KEY_1: click_mode_ = ClickMode::kSelect; break;
            case GLFW_KEY_2: click_mode_ = ClickMode::kSpawn; break;
            case GLFW_KEY_3: click_mode_ = ClickMode::kGoal; break;
            case GLFW_KEY_4: click_mode_ = ClickMode::kDrag; break;
            case GLFW_KEY_5: click_mode_ = ClickMode::kCrate; break;
            default: --key_presses_; break;
        }
    }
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
        if (d < span(creatures_[id].species) && t < best_d) {
            best_d = t;
            best = id;
        }
    }
    return best;
}

int DemoApp::pickObstacle(float x, float y) const {
    const auto hit = pickTerrain(x, y);
    if (!hit) return -1;
    for (size_t i = 0; i < obstacles_.size(); ++i)
        if (obstacles_[i].geometry_id == hit->geometry_id) return int(i);
    return -1;
}

void DemoApp::addCrate(const vec3& at_ws) {
    world::ObstacleDesc d;
    d.shape = world::ObstacleShape::kBox;
    // Sized for the creature chosen in the spawn panel.
    d.half_extents_m = vec3(0.6f, 0.2f, 0.6f) * std::max(span(spawn_species_), 0.1f);
    d.tag = crate_forbidden_ ? world::SurfaceTag::kForbidden : world::SurfaceTag::kWalkable;
    d.pose_ws = glm::translate(mat4(1.0f), at_ws + vec3(0, d.half_extents_m.y, 0));
    d.motion.kind = world::MotionKind::kUser;  // draggable
    auto id = world_->addObstacle(d);
    if (!id) {
        obstacle_status_ = "crate: " + id.error();
        log(obstacle_status_);
        return;
    }
    const std::string name = std::string(crate_forbidden_ ? "forbidden" : "walkable") + " crate " +
                             std::to_string(obstacles_.size());
    obstacles_.push_back({*id, d, name, true, d.pose_ws});
    world_->commit();
    obstacle_status_ = "added " + name;
    log(obstacle_status_);
}

void DemoApp::handleMouse() {
    ImGuiIO& io = ImGui::GetIO();
    const float w = float(window_->framebufferWidth()), h = float(window_->framebufferHeight());
    const vec2 m(io.MousePos.x * io.DisplayFramebufferScale.x,
                 io.MousePos.y * io.DisplayFramebufferScale.y);
    const bool over_scene = !io.WantCaptureMouse && io.MousePos.x > -1e6f;
    // Hover: the creature (or, when dragging obstacles, the obstacle) under the cursor;
    // the lists highlight it, and hovering a list entry highlights it in the scene.
    hovered_ = over_scene ? pickCreature(m.x, m.y) : loco::kNoCreature;
    hovered_obstacle_ = over_scene && click_mode_ == ClickMode::kDrag ? pickObstacle(m.x, m.y) : -1;
    if (!over_scene) {
        if (!io.MouseDown[0]) dragged_obstacle_ = -1;
        return;
    }
    bool camera_moved = false;
    if (io.MouseDown[1]) {
        camera_.orbit(-io.MouseDelta.x * 0.006f, io.MouseDelta.y * 0.006f);
        camera_moved = true;
    }
    if (io.MouseDown[2] || (io.MouseDown[0] && io.KeyShift)) {
        camera_.pan(io.MouseDelta.x, io.MouseDelta.y, h);
        camera_moved = true;
    }
    if (io.MouseWheel != 0.0f) {
        zoomAt(std::pow(0.88f, io.MouseWheel), m.x, m.y);
        camera_moved = true;
    }
    if (camera_moved) keepCameraAboveGround();

    if (ImGui::IsMouseClicked(0) && !io.KeyShift) {
        switch (click_mode_) {
            case ClickMode::kSelect: {
                const loco::CreatureId id = pickCreature(m.x, m.y);
                // A miss selects nothing else and sets no goal (that is the goal mode's).
                if (id != loco::kNoCreature)
                    select(id);
                else
                    scene_status_ = "no creature there (goals: set goal mode, key 3)";
                break;
            }
            case ClickMode::kSpawn:
                if (auto hit = pickTerrain(m.x, m.y)) {
                    if (Status st = spawnMany(spawn_species_, hit->point_ws, spawn_count_); !st) {
                        spawn_status_ = st.error();
                    } else {
                        spawn_status_ = "spawned " + std::to_string(spawn_count_) + " " +
                                        species_[size_t(spawn_species_)].creature.name;
                    }
                    log(spawn_status_);
                }
                break;
            case ClickMode::kGoal:
                if (auto hit = pickTerrain(m.x, m.y)) {
                    if (io.KeyCtrl) {
                        for (loco::CreatureId id : crowd_->ids()) setGoal(id, hit->point_ws);
                        scene_status_ = "goal set for every creature";
                    } else if (creature(selected_)) {
                        setGoal(selected_, hit->point_ws);
                        scene_status_ = "goal set for #" + std::to_string(selected_);
                    } else {
                        scene_status_ = "select a creature first (ctrl: all)";
                    }
                    log(scene_status_);
                }
                break;
            case ClickMode::kDrag: dragged_obstacle_ = pickObstacle(m.x, m.y); break;
            case ClickMode::kCrate:
                if (auto hit = pickTerrain(m.x, m.y)) addCrate(hit->point_ws);
                break;
        }
    }
    if (dragged_obstacle_ >= 0 && io.MouseDown[0]) {
        // Move the obstacle's origin, in its own horizontal plane, under the cursor.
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
                if (Status st = world_->setTransform(o.geometry_id, o.frozen_pose_ws); !st) {
                    obstacle_status_ = st.error();
                    log(obstacle_status_);
                }
                world_->commit();
            }
        }
    }
    if (!io.MouseDown[0]) dragged_obstacle_ = -1;
}

void DemoApp::handleDriving(float dt_s) {
    DemoCreature* dc = creature(selected_);
    const bool typing = window_->hasImGui() && ImGui::GetIO().WantCaptureKeyboard;
    if (dc && !typing) {
        GLFWwindow* win = window_->handle();
        auto down = [&](int k) { return glfwGetKey(win, k) == GLFW_PRESS; };
        const float fwd = float(down(GLFW_KEY_W) || down(GLFW_KEY_UP)) -
                          float(down(GLFW_KEY_S) || down(GLFW_KEY_DOWN));
        const float turn = float(down(GLFW_KEY_A) || down(GLFW_KEY_LEFT)) -
                           float(down(GLFW_KEY_D) || down(GLFW_KEY_RIGHT));
        const float strafe = float(down(GLFW_KEY_E)) - float(down(GLFW_KEY_Q));
        if (fwd != 0.0f || turn != 0.0f || strafe != 0.0f) {
            const auto& c = species_[size_t(dc->species)].creature;
            const loco::PoseView pv = crowd_->pose(selected_);
            const quat q = pv.body[0].orientation_ws;
            const vec3 forward = q * vec3(0, 0, 1), right = q * vec3(1, 0, 0);
            const float heading =
                crowd_->heading(selected_) + turn * c.limits.max_turn_rate_radps * dt_s * 4.0f;
            const vec3 v = (forward * fwd + right * strafe) * c.limits.max_speed_mps;
            crowd_->setDesiredVelocity(selected_, v, heading);
            dc->driving = true;
            dc->goal_ws.reset();
            dc->path_ws.clear();
        } else if (dc->driving) {
            crowd_->stop(selected_);
            dc->driving = false;
        }
    }
    if (follow_ && creature(selected_)) {
        camera_.follow(crowd_->position(selected_), dt_s);
        keepCameraAboveGround();
    }
}

void DemoApp::zoomAt(float factor, float x_px, float y_px) {
    // The point under the cursor stays under it: the target moves toward it as the
    // distance shrinks. Over the sky, zoom about the target.
    if (auto hit = pickTerrain(x_px, y_px)) {
        const float before = camera_.distance_m;
        camera_.zoom(factor);
        const float f = camera_.distance_m / std::max(before, 1e-6f);
        camera_.target_ws = hit->point_ws + (camera_.target_ws - hit->point_ws) * f;
    } else {
        camera_.zoom(factor);
    }
}

void DemoApp::keepCameraAboveGround() {
    const vec3 up(0.0f, 1.0f, 0.0f);
    for (int i = 0; i < 40; ++i) {
        const vec3 eye = camera_.eye();
        const world::RayHit g = world_->groundBelow(eye, up, 1000.0f, 2000.0f);
        const float clearance = std::max(0.05f, kEyeClearance * camera_.distance_m);
        if (!g.hit || eye.y >= g.point_ws.y + clearance) return;
        // Raise the eye: pitch up by a little, until it clears the ground.
        camera_.orbit(0.0f, 0.05f);
        if (camera_.pitch_rad >= 1.49f) {
            camera_.target_ws.y += clearance;
        }
    }
}

void DemoApp::frameSelected() {
    if (!creature(selected_)) {
        scene_status_ = "nothing selected to frame";
        log(scene_status_);
        return;
    }
    camera_.target_ws = crowd_->position(selected_);
    camera_.distance_m = 9.0f * span(creatures_[selected_].species);
    keepCameraAboveGround();
}

// For the toolbar and the dump.
const char* clickModeName(ClickMode m) { return modeName(m); }

}  // namespace tarsus::demo
