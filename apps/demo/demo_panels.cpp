// Panel placement and memory: every panel starts from the default layout (demo_layout.h),
// Dear ImGui keeps where the user moved it and the demo saves ImGui's own ini text (with
// a "[TarsusDemo][panels]" section of which panels are open) atomically beside the
// user's config. A resize re-anchors every panel; a panel found outside the window (a
// layout kept from a bigger one) is moved back in. --dump-ui writes ImGui's own window
// rectangles and what the panels show, for the user-level tests.
#include <imgui.h>
#include <imgui_internal.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "demo_app.h"
#include "tarsus/core/atomic_file.h"
#include "tarsus/locomotion/gait_desc.h"

namespace tarsus::demo {
namespace {

constexpr const char* kSettingsType = "TarsusDemo";

ImVec2 toVec(float x, float y) { return ImVec2(x, y); }

}  // namespace

bool DemoApp::beginPanel(Panel p, int flags) {
    const size_t i = size_t(p);
    if (!show_[i]) return false;
    const ImGuiIO& io = ImGui::GetIO();
    const float W = io.DisplaySize.x, H = io.DisplaySize.y;
    const PanelRect def = defaultLayout(W, H)[i];
    ImGuiCond cond = ImGuiCond_FirstUseEver;
    PanelRect r = def;
    if (reset_layout_) {
        cond = ImGuiCond_Always;
        ImGui::SetNextWindowCollapsed(false, ImGuiCond_Always);
    } else if (reanchor_ && panel_seen_[i]) {
        cond = ImGuiCond_Always;
        r = reanchor(panel_rect_[i], old_w_, old_h_, W, H);
    } else if (panel_seen_[i] && !inside(panel_rect_[i], W, H)) {
        // Kept from a bigger window, or dragged past an edge: back inside.
        cond = ImGuiCond_Always;
        r = fitInside(panel_rect_[i], W, H);
    }
    ImGui::SetNextWindowPos(toVec(r.x, r.y), cond);
    ImGui::SetNextWindowSize(toVec(r.w, r.h), cond);
    ImGui::SetNextWindowBgAlpha(0.82f);
    const bool closable = p != Panel::kToolbar;
    const bool visible = ImGui::Begin(panelTitle(p), closable ? &show_[i] : nullptr, flags);
    const ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
    panel_rect_[i] = {pos.x, pos.y, size.x, size.y};
    panel_seen_[i] = true;
    if (!visible) {
        ImGui::End();
        return false;
    }
    return true;
}

void DemoApp::endPanel() { ImGui::End(); }

void DemoApp::noteItem(const std::string& name) {
    if (options_.dump_ui_path.empty()) return;
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    items_.push_back({name, {a.x, a.y, b.x - a.x, b.y - a.y}});
}

void DemoApp::registerSettingsHandler() {
    ImGuiSettingsHandler h;
    h.TypeName = kSettingsType;
    h.TypeHash = ImHashStr(kSettingsType);
    h.UserData = this;
    h.ReadOpenFn = [](ImGuiContext*, ImGuiSettingsHandler*, const char* name) -> void* {
        return std::strcmp(name, "panels") == 0 ? reinterpret_cast<void*>(1) : nullptr;
    };
    h.ReadLineFn = [](ImGuiContext*, ImGuiSettingsHandler* handler, void*, const char* line) {
        auto* app = static_cast<DemoApp*>(handler->UserData);
        const char* eq = std::strchr(line, '=');
        if (!eq) return;
        const std::string key(line, size_t(eq - line));
        for (size_t p = 0; p < kPanelCount; ++p)
            if (key == panelTitle(Panel(p)) && Panel(p) != Panel::kToolbar)
                app->show_[p] = eq[1] == '1';
    };
    h.WriteAllFn = [](ImGuiContext*, ImGuiSettingsHandler* handler, ImGuiTextBuffer* out) {
        auto* app = static_cast<DemoApp*>(handler->UserData);
        out->appendf("[%s][panels]\n", kSettingsType);
        for (size_t p = 0; p < kPanelCount; ++p)
            out->appendf("%s=%d\n", panelTitle(Panel(p)), app->show_[p] ? 1 : 0);
        out->append("\n");
    };
    ImGui::GetCurrentContext()->SettingsHandlers.push_back(h);
}

void DemoApp::loadLayout() {
    // Headless runs (tests, screenshots) keep no layout unless --layout names one.
    if (options_.frames > 0 && options_.layout_path.empty()) return;
    layout_path_ = layoutFilePath(options_.layout_path);
    if (layout_path_.empty()) {
        log("no layout file: neither XDG_CONFIG_HOME nor HOME is set");
        return;
    }
    if (options_.reset_layout) {
        reset_layout_ = true;
        log("layout reset (--reset-layout); it will be kept in " + layout_path_);
        return;
    }
    std::ifstream in(layout_path_, std::ios::binary);
    if (!in) {
        log("first launch: default layout (kept in " + layout_path_ + ")");
        return;
    }
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    ImGui::LoadIniSettingsFromMemory(text.data(), text.size());
    log("layout from " + layout_path_);
}

void DemoApp::saveLayoutIfNeeded(bool force) {
    if (layout_path_.empty() || !window_ || !window_->hasImGui()) return;
    ImGuiIO& io = ImGui::GetIO();
    if (!io.WantSaveIniSettings && !force) return;
    io.WantSaveIniSettings = false;
    size_t n = 0;
    const char* text = ImGui::SaveIniSettingsToMemory(&n);
    std::error_code ec;
    const std::filesystem::path dir = std::filesystem::path(layout_path_).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    if (Status st = writeFileAtomic(layout_path_, std::string_view(text, n)); !st)
        log("layout not saved: " + st.error());
}

void DemoApp::dumpUi() {
    if (options_.dump_ui_path.empty()) return;
    if (last_dump_s_ >= 0.0 && wall_time_s_ - last_dump_s_ < 0.1 && options_.frames <= 0) return;
    using nlohmann::json;
    const ImGuiIO& io = ImGui::GetIO();
    json j;
    j["viewport"] = {io.DisplaySize.x, io.DisplaySize.y};
    j["framebuffer"] = {window_->framebufferWidth(), window_->framebufferHeight()};
    j["sim_time_s"] = sim_time_s_;
    j["wall_time_s"] = wall_time_s_;
    // Dear ImGui's own window data: every top-level window submitted this frame.
    json windows = json::array(), popups = json::array();
    for (ImGuiWindow* w : ImGui::GetCurrentContext()->Windows) {
        if (!w->Active || w->Hidden) continue;
        if (std::strncmp(w->Name, "Debug##", 7) == 0) continue;
        if (w->Flags & (ImGuiWindowFlags_ChildWindow | ImGuiWindowFlags_Tooltip)) continue;
        // content_w over region_w: something in it is cut off at the right edge.
        json e = {{"name", w->Name},
                  {"x", w->Pos.x},
                  {"y", w->Pos.y},
                  {"w", w->Size.x},
                  {"h", w->Size.y},
                  {"collapsed", w->Collapsed},
                  {"content_w", w->ContentSize.x},
                  {"content_h", w->ContentSize.y},
                  {"region_w", w->ContentRegionRect.GetWidth()},
                  {"region_h", w->ContentRegionRect.GetHeight()},
                  {"scroll_max_y", w->ScrollMax.y}};
        ((w->Flags & ImGuiWindowFlags_Popup) ? popups : windows).push_back(e);
    }
    j["windows"] = windows;
    j["popups"] = popups;
    json items = json::object();
    for (const auto& [name, r] : items_) items[name] = {r.x, r.y, r.w, r.h};
    j["items"] = items;
    json shown = json::object();
    for (size_t p = 0; p < kPanelCount; ++p) shown[panelTitle(Panel(p))] = show_[p];
    j["panels_shown"] = shown;
    j["layout_file"] = layout_path_;
    j["mode"] = clickModeName(click_mode_);
    j["text_input"] = io.WantTextInput;  // a text field has the keyboard
    j["paused"] = paused_;
    j["pause_toggles"] = pause_toggles_;
    j["key_presses"] = key_presses_;
    j["selected"] = creature(selected_) ? int64_t(selected_) : int64_t(-1);
    j["hovered"] = creature(hovered_) ? int64_t(hovered_) : int64_t(-1);
    j["undo"] = undo_.size();
    j["redo"] = redo_.size();
    if (DemoCreature* dc = creature(selected_)) {
        const Species& sp = species_[size_t(dc->species)];
        j["gait_panel"] = {{"creature", selected_},
                           {"species", sp.creature.name},
                           {"pattern", loco::gaitPatternName(dc->gait.pattern)},
                           {"species_pattern", loco::gaitPatternName(sp.gait.pattern)},
                           {"file", dc->gait_file},
                           {"status", gait_status_},
                           {"file_status", gait_file_status_}};
    }
    const float fw = float(window_->framebufferWidth()), fh = float(window_->framebufferHeight());
    json creatures = json::array();
    for (loco::CreatureId id : crowd_->ids()) {
        if (creatures.size() >= 64) break;
        const DemoCreature& dc = creatures_[id];
        vec2 px(0.0f);
        const bool front = render::projectToScreen(camera_, crowd_->position(id), fw, fh, &px);
        creatures.push_back(
            {{"id", id},
             {"species", species_[size_t(dc.species)].creature.name},
             {"pattern", loco::gaitPatternName(dc.gait.pattern)},
             {"screen", {px.x, px.y}},
             {"on_screen", front && px.x >= 0 && px.y >= 0 && px.x < fw && px.y < fh},
             {"goal", dc.goal_ws.has_value()}});
    }
    j["creatures"] = creatures;
    j["creature_count"] = crowd_->size();
    j["obstacle_count"] = obstacles_.size();
    vec2 tp(0.0f);
    render::projectToScreen(camera_, camera_.target_ws, fw, fh, &tp);
    j["camera_target_screen"] = {tp.x, tp.y};
    j["camera_eye"] = {camera_.eye().x, camera_.eye().y, camera_.eye().z};
    {
        const world::RayHit g = world_->groundBelow(camera_.eye(), vec3(0, 1, 0), 1000.0f, 2000.0f);
        j["camera_ground_y"] = g.hit ? json(g.point_ws.y) : json(nullptr);
    }
    json tail = json::array();
    for (size_t k = log_.size() > 8 ? log_.size() - 8 : 0; k < log_.size(); ++k)
        tail.push_back(log_[k]);
    j["log_tail"] = tail;
    j["status"] = {{"spawn", spawn_status_},
                   {"gait", gait_status_},
                   {"gait_file", gait_file_status_},
                   {"obstacles", obstacle_status_},
                   {"scene", scene_status_}};
    j["overwrite_prompt"] = overwrite_path_;
    const std::string text = j.dump(1) + "\n";
    last_dump_s_ = wall_time_s_;
    if (text == last_dump_) return;
    last_dump_ = text;
    if (Status st = writeFileAtomic(options_.dump_ui_path, text); !st)
        log("--dump-ui: " + st.error());
}

}  // namespace tarsus::demo
