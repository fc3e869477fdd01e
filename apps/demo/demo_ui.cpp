// The demo's ImGui panels: spawn, gait tuning, planner debug toggles, obstacles, stats,
// time controls and the Hildebrand gait diagram.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <array>

#include "demo_app.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/gait_file.h"

namespace tarsus::demo {
namespace {
const std::array<loco::GaitPattern, 5> kPatterns = {
    loco::GaitPattern::kTripod, loco::GaitPattern::kTetrapod, loco::GaitPattern::kRipple,
    loco::GaitPattern::kWave, loco::GaitPattern::kMetachronal};
}  // namespace

void DemoApp::drawUi() {
    if (!window_->hasImGui()) return;
    uiStats();
    if (show_spawn_panel_) uiSpawn();
    if (show_gait_panel_) uiGait();
    if (show_obstacles_panel_) uiObstacles();
    if (show_diagram_) uiGaitDiagram();
}

void DemoApp::uiStats() {
    ImGui::SetNextWindowPos(ImVec2(6, 6), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(250, 0), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.75f);
    ImGui::Begin("tarsus");
    const ImGuiIO& io = ImGui::GetIO();
    ImGui::Text("%.1f fps  (%.2f ms)", double(io.Framerate),
                1000.0 / double(std::max(io.Framerate, 1e-3f)));
    const loco::StageTimes st = crowd_->lastStageTimes();
    ImGui::Text("creatures %zu   rays/frame %llu", crowd_->size(), (unsigned long long)st.rays);
    if (ImGui::BeginTable("stages", 2)) {
        auto row = [](const char* n, double ms) {
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(n);
            ImGui::TableNextColumn();
            ImGui::Text("%7.3f ms", ms);
        };
        row("controller", double(st.controller_ns) * 1e-6);
        row("gait", double(st.gait_ns) * 1e-6);
        row("planning", double(st.planner_ns) * 1e-6);
        row("pelvis", double(st.pelvis_ns) * 1e-6);
        row("IK", double(st.ik_ns) * 1e-6);
        row("step (wall)", double(st.step_ns) * 1e-6);
        row("render", render_ms_);
        ImGui::EndTable();
    }
    ImGui::TextDisabled("stages: CPU time summed over threads");
    size_t per_lod[4] = {0, 0, 0, 0};
    for (loco::CreatureId id : crowd_->ids()) ++per_lod[size_t(crowd_->pose(id).lod)];
    ImGui::Text("LOD  full %zu  reduced %zu  coarse %zu  off %zu", per_lod[0], per_lod[1],
                per_lod[2], per_lod[3]);
    if (!ImGui::CollapsingHeader("controls",
                                 ImGuiTreeNodeFlags_DefaultOpen * int(options_.frames <= 0))) {
        ImGui::End();
        return;
    }
    ImGui::Checkbox("pause (space)", &paused_);
    ImGui::SameLine();
    if (ImGui::Button("step (N)")) step_once_ = true;
    ImGui::SliderFloat("time scale", &time_scale_, 0.05f, 2.0f, "%.2fx",
                       ImGuiSliderFlags_Logarithmic);
    ImGui::Separator();
    ImGui::TextUnformatted("show");
    ImGui::Checkbox("candidate footprints", &draw_candidates_);
    ImGui::Checkbox("chosen footprints + trajectories", &draw_chosen_);
    ImGui::Checkbox("support polygon + ground plane", &draw_support_);
    ImGui::Checkbox("LOD colours", &color_lod_);
    ImGui::Separator();
    ImGui::Checkbox("spawn", &show_spawn_panel_);
    ImGui::SameLine();
    ImGui::Checkbox("gait", &show_gait_panel_);
    ImGui::SameLine();
    ImGui::Checkbox("obstacles", &show_obstacles_panel_);
    ImGui::SameLine();
    ImGui::Checkbox("diagram", &show_diagram_);
    ImGui::Checkbox("camera follows selection (F)", &follow_);
    if (!status_line_.empty()) ImGui::TextWrapped("%s", status_line_.c_str());
    ImGui::TextDisabled(
        "right-drag orbit, middle/shift-drag pan, wheel zoom\n"
        "WASD/arrows drive, Q/E strafe, click: select / goal");
    ImGui::End();
}

void DemoApp::uiSpawn() {
    ImGui::SetNextWindowPos(ImVec2(6, float(window_->framebufferHeight()) - 30),
                            ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowCollapsed(true, ImGuiCond_FirstUseEver);
    ImGui::Begin("spawn");
    std::vector<const char*> names;
    for (const Species& s : species_) names.push_back(s.creature.name.c_str());
    if (!names.empty()) {
        spawn_species_ = std::clamp(spawn_species_, 0, int(names.size()) - 1);
        ImGui::Combo("creature", &spawn_species_, names.data(), int(names.size()));
    }
    static std::string load_path;
    ImGui::InputText("creature file", &load_path);
    ImGui::SameLine();
    if (ImGui::Button("load")) {
        const int s = speciesIndex(load_path);
        if (s >= 0) {
            spawn_species_ = s;
            status_line_ = "loaded " + species_[size_t(s)].creature.name;
        }
    }
    ImGui::TextUnformatted("count:");
    for (int n : {1, 10, 100, 1000}) {
        ImGui::SameLine();
        ImGui::RadioButton(std::to_string(n).c_str(), &spawn_count_, n);
    }
    int mode = int(click_mode_);
    ImGui::TextUnformatted("left click:");
    ImGui::RadioButton("select / goal", &mode, int(ClickMode::kSelect));
    ImGui::SameLine();
    ImGui::RadioButton("spawn", &mode, int(ClickMode::kSpawn));
    ImGui::SameLine();
    ImGui::RadioButton("goal for all", &mode, int(ClickMode::kGoal));
    click_mode_ = ClickMode(mode);
    if (ImGui::Button("spawn here") && !species_.empty())
        spawnMany(spawn_species_, camera_.target_ws, spawn_count_);
    ImGui::SameLine();
    if (ImGui::Button("remove selected") && selected_ != loco::kNoCreature) {
        crowd_->remove(selected_);
        select(loco::kNoCreature);
    }
    ImGui::SameLine();
    if (ImGui::Button("remove all")) {
        std::vector<loco::CreatureId> ids(crowd_->ids().begin(), crowd_->ids().end());
        for (auto id : ids) crowd_->remove(id);
        select(loco::kNoCreature);
    }
    ImGui::End();
}

void DemoApp::uiGait() {
    ImGui::SetNextWindowPos(ImVec2(float(window_->framebufferWidth()) - 306, 6),
                            ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(300, 0), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowCollapsed(options_.panel != "gait" && options_.frames > 0,
                                  ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.75f);
    ImGui::Begin("gait");
    if (selected_ == loco::kNoCreature || !crowd_->contains(selected_)) {
        ImGui::TextWrapped("Select a creature (click it) to tune its gait.");
        ImGui::End();
        return;
    }
    Species& sp = species_[size_t(species_of_[selected_])];
    loco::GaitDesc& g = sp.gait;
    ImGui::Text("%s #%u", sp.creature.name.c_str(), selected_);
    static bool apply_all = true;
    ImGui::Checkbox("apply to every creature of this species", &apply_all);
    bool changed = false;
    int pat = 0;
    for (size_t i = 0; i < kPatterns.size(); ++i)
        if (kPatterns[i] == g.pattern) pat = int(i);
    std::array<const char*, kPatterns.size()> pnames{};
    for (size_t i = 0; i < kPatterns.size(); ++i) pnames[i] = loco::gaitPatternName(kPatterns[i]);
    if (g.pattern == loco::GaitPattern::kExplicit)
        ImGui::TextDisabled("pattern: explicit offsets (file)");
    if (ImGui::Combo("pattern", &pat, pnames.data(), int(pnames.size()))) {
        g.pattern = kPatterns[size_t(pat)];
        g.name = loco::gaitPatternName(g.pattern);
        g.phase_offsets.clear();
        changed = true;
    }
    changed |= ImGui::SliderFloat("tempo min (Hz)", &g.tempo_min_hz, 0.05f, 10.0f, "%.2f");
    changed |= ImGui::SliderFloat("tempo max (Hz)", &g.tempo_max_hz, 0.05f, 10.0f, "%.2f");
    g.tempo_max_hz = std::max(g.tempo_max_hz, g.tempo_min_hz);
    changed |= ImGui::SliderFloat("duty factor slow", &g.duty_factor_slow, 0.05f, 0.95f, "%.2f");
    changed |= ImGui::SliderFloat("duty factor fast", &g.duty_factor_fast, 0.05f, 0.95f, "%.2f");
    g.duty_factor_fast = std::min(g.duty_factor_fast, g.duty_factor_slow);
    changed |= ImGui::SliderFloat("stride (× leg span)", &g.stride_scale, 0.05f, 4.0f, "%.2f");
    changed |=
        ImGui::SliderFloat("step height (× leg span)", &g.step_height_scale, 0.0f, 2.0f, "%.2f");
    changed |= ImGui::SliderFloat("feet spacing", &g.feet_spacing_scale, 0.3f, 2.0f, "%.2f");
    if (changed) {
        Status st = crowd_->setGait(selected_, g);
        if (st && apply_all)
            for (loco::CreatureId id : crowd_->ids())
                if (species_of_[id] == species_of_[selected_]) st = crowd_->setGait(id, g);
        status_line_ = st ? "gait updated" : st.error();
    }
    ImGui::Separator();
    loco::CreatureDesc& cd = sp.creature;
    float turn_deg = cd.limits.max_turn_rate_radps * 180.0f / kPi;
    bool body_changed = false;
    body_changed |= ImGui::SliderFloat("max speed (m/s)", &cd.limits.max_speed_mps, 0.01f, 5.0f,
                                       "%.2f", ImGuiSliderFlags_Logarithmic);
    if (ImGui::SliderFloat("turn rate (deg/s)", &turn_deg, 5.0f, 720.0f, "%.0f")) {
        cd.limits.max_turn_rate_radps = turn_deg * kPi / 180.0f;
        body_changed = true;
    }
    body_changed |= ImGui::SliderFloat("body height (m)", &cd.body.standing_height_m, 0.001f, 2.0f,
                                       "%.3f", ImGuiSliderFlags_Logarithmic);
    if (body_changed) {
        Status st;
        for (loco::CreatureId id : crowd_->ids())
            if (species_of_[id] == species_of_[selected_] && st) st = crowd_->setCreature(id, cd);
        status_line_ = st ? "creature updated" : st.error();
    }
    ImGui::Separator();
    loco::LodSettings lod = crowd_->settings().lod;
    bool lod_changed = ImGui::Checkbox("level of detail", &lod.enabled);
    lod_changed |= ImGui::SliderFloat("full up to (m)", &lod.full_m, 0.5f, 200.0f, "%.1f");
    lod_changed |= ImGui::SliderFloat("reduced up to (m)", &lod.reduced_m, 0.5f, 400.0f, "%.1f");
    lod_changed |= ImGui::SliderFloat("coarse up to (m)", &lod.coarse_m, 0.5f, 1000.0f, "%.1f");
    if (lod_changed) crowd_->setLodSettings(lod);
    int iters = crowd_->settings().ik_iterations;
    if (ImGui::SliderInt("IK iterations", &iters, 1, 50)) crowd_->setIkIterations(iters);
    const loco::PoseView pv = crowd_->pose(selected_);
    ImGui::Text("tempo %.2f Hz   duty %.2f   speed %.2f m/s", double(pv.tempo_hz),
                double(pv.duty_factor), double(glm::length(pv.velocity_ws)));
    ImGui::Text("steps taken %llu", (unsigned long long)crowd_->stepsTaken(selected_));
    ImGui::Separator();
    static std::string gait_path, creature_path;
    if (gait_path.empty()) gait_path = sp.gait_path.empty() ? g.name + ".json" : sp.gait_path;
    if (creature_path.empty()) creature_path = sp.creature_path;
    ImGui::InputText("gait file", &gait_path);
    if (ImGui::Button("save gait")) {
        Status st = scene::saveGait(g, gait_path);
        status_line_ = st ? "saved " + gait_path : st.error();
    }
    ImGui::SameLine();
    if (ImGui::Button("load gait")) {
        auto lg = scene::loadGait(gait_path);
        if (lg) {
            g = *lg;
            Status st = crowd_->setGait(selected_, g);
            if (st && apply_all)
                for (loco::CreatureId id : crowd_->ids())
                    if (species_of_[id] == species_of_[selected_]) st = crowd_->setGait(id, g);
            status_line_ = st ? "loaded " + gait_path : st.error();
        } else {
            status_line_ = lg.error();
        }
    }
    ImGui::InputText("creature file", &creature_path);
    if (ImGui::Button("save creature")) {
        Status st = scene::saveCreature(sp.creature, creature_path);
        status_line_ = st ? "saved " + creature_path : st.error();
    }
    ImGui::End();
}

void DemoApp::uiObstacles() {
    ImGui::Begin("obstacles");
    int mode = int(click_mode_);
    ImGui::RadioButton("drag obstacles", &mode, int(ClickMode::kDrag));
    ImGui::RadioButton("add crate on click", &mode, int(ClickMode::kCrate));
    ImGui::SameLine();
    ImGui::Checkbox("forbidden", &crate_forbidden_);
    click_mode_ = ClickMode(mode);
    for (size_t i = 0; i < obstacles_.size(); ++i) {
        DemoObstacle& o = obstacles_[i];
        ImGui::PushID(int(i));
        const char* tag = o.desc.tag == world::SurfaceTag::kForbidden ? "forbidden" : "walkable";
        const bool scripted = o.desc.motion.kind != world::MotionKind::kStatic &&
                              o.desc.motion.kind != world::MotionKind::kUser;
        ImGui::Text("#%u %s", o.geometry_id, tag);
        if (scripted) {
            ImGui::SameLine();
            bool on = o.motion_enabled;
            if (ImGui::Checkbox("scripted motion", &on)) {
                if (!on) o.frozen_pose_ws = world_->geometryTransform(o.geometry_id);
                o.motion_enabled = on;
            }
        }
        ImGui::PopID();
    }
    ImGui::End();
}

void DemoApp::uiGaitDiagram() {
    if (selected_ == loco::kNoCreature || gait_history_.empty()) return;
    const size_t legs = gait_history_.back().size();
    if (legs == 0) return;
    const float row_h = std::clamp(96.0f / float(legs), 2.0f, 12.0f);
    const float width = 300.0f;
    ImGui::SetNextWindowPos(ImVec2(float(window_->framebufferWidth()) - width - 60,
                                   float(window_->framebufferHeight()) - 56 - row_h * float(legs)),
                            ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.75f);
    ImGui::Begin("gait diagram", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    ImGui::TextDisabled("stance (dark), last 4 s");
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    ImDrawList* dl = ImGui::GetWindowDrawList();
    const float col_w = width / float(gait_history_.size());
    for (size_t leg = 0; leg < legs; ++leg) {
        const float y0 = origin.y + float(leg) * row_h;
        dl->AddRectFilled(ImVec2(origin.x, y0), ImVec2(origin.x + width, y0 + row_h - 1),
                          IM_COL32(235, 235, 235, 255));
        // Merge runs of stance into single rectangles.
        size_t f = 0;
        while (f < gait_history_.size()) {
            if (leg >= gait_history_[f].size() || !gait_history_[f][leg]) {
                ++f;
                continue;
            }
            size_t e = f;
            while (e < gait_history_.size() && leg < gait_history_[e].size() &&
                   gait_history_[e][leg])
                ++e;
            dl->AddRectFilled(ImVec2(origin.x + float(f) * col_w, y0),
                              ImVec2(origin.x + float(e) * col_w, y0 + row_h - 1),
                              IM_COL32(40, 40, 60, 255));
            f = e;
        }
    }
    const auto& c = species_[size_t(species_of_[selected_])].creature;
    if (row_h >= 9.0f)
        for (size_t leg = 0; leg < legs && leg < c.legs.size(); ++leg)
            dl->AddText(ImVec2(origin.x + width + 4, origin.y + float(leg) * row_h - 2),
                        IM_COL32(255, 255, 255, 255), c.legs[leg].name.c_str());
    ImGui::Dummy(ImVec2(width + 24, row_h * float(legs)));
    ImGui::End();
}

}  // namespace tarsus::demo
