// The demo's panels but the gait panel and the inspector: toolbar (modes, camera, time,
// layout), stats (on wall and simulated time), spawn (with the creature list), obstacles,
// log and the Hildebrand gait diagram (over the last 4 s of simulated time). Every
// status line sits next to the control that caused it, and goes to the log too.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <array>

#include "demo_app.h"

namespace tarsus::demo {
namespace {

// A status line under its control: errors (which name a file or field, "X: problem")
// in red.
void statusLine(const std::string& s) {
    if (s.empty()) return;
    const bool error = s.find(": ") != std::string::npos;
    if (error) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
    ImGui::PushTextWrapPos(0.0f);
    ImGui::TextUnformatted(s.c_str());
    ImGui::PopTextWrapPos();
    if (error) ImGui::PopStyleColor();
}

}  // namespace

void DemoApp::drawUi() {
    if (!window_->hasImGui()) return;
    const ImGuiIO& io = ImGui::GetIO();
    const float W = io.DisplaySize.x, H = io.DisplaySize.y;
    // A resize re-anchors every panel (this frame only).
    reanchor_ = layout_w_ > 0.0f && (W != layout_w_ || H != layout_h_);
    old_w_ = layout_w_;
    old_h_ = layout_h_;
    if (reanchor_)
        log("window " + std::to_string(int(W)) + "x" + std::to_string(int(H)) +
            ": panels re-anchored");
    uiToolbar();
    uiStats();
    uiSpawn();
    uiGait();
    uiInspector();
    uiObstacles();
    uiGaitDiagram();
    uiLog();
    uiPathPrompt();
    uiOverwritePrompt();
    reset_layout_ = false;
    reanchor_ = false;
    layout_w_ = W;
    layout_h_ = H;
}

void DemoApp::uiToolbar() {
    if (!beginPanel(Panel::kToolbar, ImGuiWindowFlags_NoScrollbar)) return;
    for (int m = 0; m < kClickModeCount; ++m) {
        if (m > 0) ImGui::SameLine();
        const bool on = int(click_mode_) == m;
        if (on) ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.85f, 0.45f, 0.1f, 1.0f));
        const char* label[] = {"select", "spawn", "goal", "drag", "crate"};
        if (ImGui::Button(label[m])) click_mode_ = ClickMode(m);
        if (on) ImGui::PopStyleColor();
        noteItem(std::string("toolbar/") + label[m]);
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip(
                "left click: %s (key %d)\nright-drag orbits, middle or shift-drag "
                "pans, the wheel zooms to the cursor",
                clickModeName(ClickMode(m)), m + 1);
    }
    if (ImGui::Button(paused_ ? "play" : "pause")) {
        paused_ = !paused_;
        ++pause_toggles_;
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("space");
    ImGui::SameLine();
    if (ImGui::Button("step")) step_once_ = true;
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("N: one step of 1/60 s");
    ImGui::SameLine();
    if (ImGui::Button("frame")) frameSelected();
    noteItem("toolbar/frame");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("F: frame the selected creature");
    {
        // (A row of its own: the toolbar is as narrow as its row of modes.)
        const bool rec = recorder_.recording();
        if (rec) ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.8f, 0.15f, 0.15f, 1.0f));
        if (ImGui::Button(rec ? "stop recording" : "record")) toggleRecording();
        if (rec) ImGui::PopStyleColor();
        noteItem("toolbar/record");
        if (ImGui::IsItemHovered() && rec)
            ImGui::SetTooltip("%s: %zu frames, %.1f MB so far; click to write it",
                              recorder_.path().c_str(), recorder_.frames(),
                              double(recorder_.memoryBytes()) / 1e6);
        else if (ImGui::IsItemHovered())
            ImGui::SetTooltip(
                "every creature's walk as glTF 2.0 (.glb) in the working folder, written "
                "when you stop (or quit)");
    }
    ImGui::SameLine();
    if (ImGui::Button("reset layout")) {
        reset_layout_ = true;  // where panels are; which are open stays
        log("layout reset");
    }
    noteItem("toolbar/reset layout");
    // What the last click in the scene did (a miss, a goal...), under the modes.
    if (scene_status_.empty())
        ImGui::TextDisabled("%s: left click", clickModeName(click_mode_));
    else
        ImGui::TextUnformatted(scene_status_.c_str());
    endPanel();
}

void DemoApp::uiStats() {
    if (!beginPanel(Panel::kStats)) return;
    // Frame rate over the last second of wall time (not over a count of frames, which
    // at 4 fps spans half a minute).
    double fps = 0.0, frame_ms = 0.0;
    if (frame_times_.size() >= 2) {
        const double span_s = frame_times_.back() - frame_times_.front();
        fps = span_s > 0.0 ? double(frame_times_.size() - 1) / span_s : 0.0;
        frame_ms = fps > 0.0 ? 1000.0 / fps : 0.0;
    }
    double ratio = 0.0;
    if (time_samples_.size() >= 2) {
        const auto& a = time_samples_.front();
        const auto& b = time_samples_.back();
        ratio = b.first > a.first ? (b.second - a.second) / (b.first - a.first) : 0.0;
    }
    ImGui::Text("%.1f fps (%.1f ms), last 1 s", fps, frame_ms);
    ImGui::Text("sim %.2f s; %.2fx real time, last 2 s", sim_time_s_, ratio);
    if (!paused_ && ratio > 0.0 && ratio < 0.9 * double(time_scale_))
        ImGui::TextColored(ImVec4(1.0f, 0.7f, 0.3f, 1.0f), "slower than asked (%.2fx)",
                           double(time_scale_));
    const loco::StageTimes st = crowd_->lastStageTimes();
    ImGui::Text("creatures %zu   rays/step %llu", crowd_->size(), (unsigned long long)st.rays);
    if (ImGui::BeginTable("stages", 2, ImGuiTableFlags_SizingFixedFit)) {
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
    ImGui::TextDisabled("last step; stages in CPU time");
    size_t per_lod[4] = {0, 0, 0, 0};
    for (loco::CreatureId id : crowd_->ids()) ++per_lod[size_t(crowd_->pose(id).lod)];
    ImGui::Text("LOD full %zu  reduced %zu", per_lod[0], per_lod[1]);
    ImGui::Text("    coarse %zu  off-screen %zu", per_lod[2], per_lod[3]);
    if (ImGui::CollapsingHeader("time and display")) {
        ImGui::PushItemWidth(-110.0f);
        ImGui::SliderFloat("time scale", &time_scale_, 0.05f, 2.0f, "%.2fx",
                           ImGuiSliderFlags_Logarithmic);
        ImGui::PopItemWidth();
        ImGui::Checkbox("candidate footprints", &draw_candidates_);
        ImGui::Checkbox("chosen footprints, swings", &draw_chosen_);
        ImGui::Checkbox("support polygon, plane", &draw_support_);
        ImGui::Checkbox("goals and paths", &draw_goals_);
        ImGui::Checkbox("LOD colours", &color_lod_);
        ImGui::Checkbox("camera follows selection (C)", &follow_);
    }
    if (ImGui::CollapsingHeader("crowd (every creature)")) {
        loco::LodSettings lod = crowd_->settings().lod;
        ImGui::PushItemWidth(-110.0f);
        bool lod_changed = ImGui::Checkbox("level of detail", &lod.enabled);
        lod_changed |= ImGui::SliderFloat("full to (m)", &lod.full_m, 0.5f, 200.0f, "%.1f");
        lod_changed |= ImGui::SliderFloat("reduced to (m)", &lod.reduced_m, 0.5f, 400.0f, "%.1f");
        lod_changed |= ImGui::SliderFloat("coarse to (m)", &lod.coarse_m, 0.5f, 1000.0f, "%.1f");
        if (lod_changed) crowd_->setLodSettings(lod);
        int iters = crowd_->settings().ik_iterations;
        if (ImGui::SliderInt("IK iterations", &iters, 1, 50)) crowd_->setIkIterations(iters);
        ImGui::PopItemWidth();
    }
    if (ImGui::CollapsingHeader("panels")) {
        for (size_t p = 1; p < kPanelCount; ++p) {
            if (p > 1 && p != 4) ImGui::SameLine();
            ImGui::Checkbox(panelTitle(Panel(p)), &show_[p]);
        }
    }
    endPanel();
}

void DemoApp::uiSpawn() {
    if (!beginPanel(Panel::kSpawn)) return;
    std::vector<const char*> names;
    for (const Species& s : species_) names.push_back(s.creature.name.c_str());
    ImGui::PushItemWidth(-80.0f);
    if (!names.empty()) {
        spawn_species_ = std::clamp(spawn_species_, 0, int(names.size()) - 1);
        ImGui::Combo("creature", &spawn_species_, names.data(), int(names.size()));
    }
    static std::string load_path;
    ImGui::InputTextWithHint("##file", "or a creature .json file", &load_path);
    ImGui::PopItemWidth();
    ImGui::SameLine();
    if (ImGui::Button("load")) {
        std::string error;
        const int s = speciesIndex(load_path, &error);
        if (s >= 0) {
            spawn_species_ = s;
            spawn_status_ = "loaded " + species_[size_t(s)].creature.name;
        } else {
            spawn_status_ = error;
        }
        log(spawn_status_);
    }
    ImGui::TextUnformatted("count");
    for (int n : {1, 10, 100, 1000}) {
        ImGui::SameLine();
        ImGui::RadioButton(std::to_string(n).c_str(), &spawn_count_, n);
    }
    if (ImGui::Button("spawn mode (2)")) click_mode_ = ClickMode::kSpawn;
    ImGui::SameLine();
    if (ImGui::Button("at the target") && !species_.empty()) {
        Status st = spawnMany(spawn_species_, camera_.target_ws, spawn_count_);
        spawn_status_ = st ? "spawned " + std::to_string(spawn_count_) + " " +
                                 species_[size_t(spawn_species_)].creature.name
                           : st.error();
        log(spawn_status_);
    }
    if (ImGui::Button("remove selected")) removeCreature(selected_);
    ImGui::SameLine();
    if (ImGui::Button("remove all")) {
        removeAll();
        spawn_status_ = "removed every creature";
        log(spawn_status_);
    }
    statusLine(spawn_status_);
    ImGui::Separator();
    ImGui::Text("creatures (%zu)", crowd_->size());
    if (ImGui::BeginChild("list", ImVec2(0, 0), false)) {
        size_t shown = 0;
        for (loco::CreatureId id : crowd_->ids()) {
            if (++shown > 500) {
                ImGui::TextDisabled("... (first 500)");
                break;
            }
            const DemoCreature& dc = creatures_[id];
            char label[96];
            std::snprintf(label, sizeof label, "%s #%u  %s%s",
                          species_[size_t(dc.species)].creature.name.c_str(), id,
                          loco::gaitPatternName(dc.gait.pattern), dc.goal_ws ? "  -> goal" : "");
            const bool was_hovered = id == hovered_;
            if (ImGui::Selectable(label, id == selected_ || was_hovered)) select(id);
            if (ImGui::IsItemHovered()) hovered_ = id;
        }
    }
    ImGui::EndChild();
    endPanel();
}

void DemoApp::uiObstacles() {
    if (!beginPanel(Panel::kObstacles)) return;
    if (ImGui::Button("drag mode (4)")) click_mode_ = ClickMode::kDrag;
    ImGui::SameLine();
    if (ImGui::Button("crate mode (5)")) click_mode_ = ClickMode::kCrate;
    ImGui::Checkbox("new crates are forbidden ground", &crate_forbidden_);
    statusLine(obstacle_status_);
    for (size_t i = 0; i < obstacles_.size(); ++i) {
        DemoObstacle& o = obstacles_[i];
        ImGui::PushID(int(i));
        const char* tag = o.desc.tag == world::SurfaceTag::kForbidden ? "forbidden" : "walkable";
        const bool scripted = o.desc.motion.kind != world::MotionKind::kStatic &&
                              o.desc.motion.kind != world::MotionKind::kUser;
        char label[128];
        std::snprintf(label, sizeof label, "%s (%s)", o.name.c_str(), tag);
        // Room for the checkbox after it: box, spacing, label.
        const ImGuiStyle& style = ImGui::GetStyle();
        const float box_w = ImGui::GetFrameHeight() + style.ItemInnerSpacing.x +
                            ImGui::CalcTextSize("moving").x + style.ItemSpacing.x + 2.0f;
        ImGui::Selectable(label, int(i) == hovered_obstacle_, 0,
                          ImVec2(scripted ? ImGui::GetContentRegionAvail().x - box_w : 0.0f, 0));
        if (ImGui::IsItemHovered()) hovered_obstacle_ = int(i);
        if (scripted) {
            ImGui::SameLine();
            bool on = o.motion_enabled;
            if (ImGui::Checkbox("moving", &on)) {
                if (!on) o.frozen_pose_ws = world_->geometryTransform(o.geometry_id);
                o.motion_enabled = on;
            }
            if (ImGui::IsItemHovered()) ImGui::SetTooltip("its scripted motion, on or off");
        }
        ImGui::PopID();
    }
    endPanel();
}

void DemoApp::uiLog() {
    if (!beginPanel(Panel::kLog)) return;
    if (ImGui::SmallButton("clear")) log_.clear();
    ImGui::SameLine();
    ImGui::TextDisabled("newest last");
    if (ImGui::BeginChild("lines", ImVec2(0, 0), false)) {
        ImGui::PushTextWrapPos(0.0f);
        for (const std::string& l : log_) ImGui::TextUnformatted(l.c_str());
        ImGui::PopTextWrapPos();
        if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY() - 4.0f) ImGui::SetScrollHereY(1.0f);
    }
    ImGui::EndChild();
    endPanel();
}

void DemoApp::uiGaitDiagram() {
    if (!beginPanel(Panel::kDiagram, ImGuiWindowFlags_NoScrollbar)) return;
    const DemoCreature* dc = creature(selected_);
    if (!dc || gait_history_.empty() || gait_history_.back().second.empty()) {
        ImGui::TextDisabled("select a creature: stance (dark)");
        ImGui::TextDisabled("and swing, last 4 s of sim time");
        endPanel();
        return;
    }
    const size_t legs = gait_history_.back().second.size();
    const auto& c = species_[size_t(dc->species)].creature;
    ImGui::TextDisabled("stance (dark), last 4 s of sim time");
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    const float label_w = 40.0f;
    const float width = std::max(40.0f, avail.x - label_w);
    const float row_h = std::clamp((avail.y - 2.0f) / float(legs), 2.0f, 14.0f);
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    ImDrawList* dl = ImGui::GetWindowDrawList();
    const double t1 = gait_history_.back().first, t0 = t1 - 4.0;
    auto xOf = [&](double t) { return origin.x + float((t - t0) / 4.0) * width; };
    for (size_t leg = 0; leg < legs; ++leg) {
        const float y0 = origin.y + float(leg) * row_h;
        dl->AddRectFilled(ImVec2(origin.x, y0), ImVec2(origin.x + width, y0 + row_h - 1),
                          IM_COL32(235, 235, 235, 255));
        // Runs of stance, each from its first sample's time to the next sample's.
        size_t f = 0;
        const size_t n = gait_history_.size();
        while (f < n) {
            const auto& row = gait_history_[f].second;
            if (leg >= row.size() || !row[leg]) {
                ++f;
                continue;
            }
            size_t e = f;
            while (e < n && leg < gait_history_[e].second.size() && gait_history_[e].second[leg])
                ++e;
            const double end_t = e < n ? gait_history_[e].first : t1;
            dl->AddRectFilled(ImVec2(xOf(std::max(gait_history_[f].first, t0)), y0),
                              ImVec2(xOf(end_t), y0 + row_h - 1), IM_COL32(40, 40, 60, 255));
            f = e;
        }
        if (row_h >= 9.0f && leg < c.legs.size())
            dl->AddText(ImVec2(origin.x + width + 4, y0 - 2), IM_COL32(255, 255, 255, 255),
                        c.legs[leg].name.c_str());
    }
    ImGui::Dummy(ImVec2(width + label_w - 4.0f, row_h * float(legs)));
    endPanel();
}

}  // namespace tarsus::demo
