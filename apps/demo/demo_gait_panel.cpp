// The gait panel: the selected creature's own gait (what the demo last gave it, not its
// species'), each field that differs from the species default marked and revertible,
// like a prefab override; "apply to species" as an explicit action; undo and redo of
// every edit (a slider drag is one edit); files the way editors do them: save, save as
// and open through a path prompt that starts in the working folder, a "modified" marker,
// and a question before anything is written into the shipped assets.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <array>
#include <filesystem>

#include "demo_app.h"
#include "tarsus/scene/creature_file.h"
#include "tarsus/scene/gait_file.h"

namespace tarsus::demo {
namespace {

namespace fs = std::filesystem;

const std::array<loco::GaitPattern, 5> kPatterns = {
    loco::GaitPattern::kTripod, loco::GaitPattern::kTetrapod, loco::GaitPattern::kRipple,
    loco::GaitPattern::kWave, loco::GaitPattern::kMetachronal};
const ImVec4 kOverrideColor(0.45f, 0.75f, 1.0f, 1.0f);
const ImVec4 kModifiedColor(1.0f, 0.7f, 0.3f, 1.0f);

struct FloatField {
    const char* label;
    float loco::GaitDesc::*field;
    float lo, hi;
};
const FloatField kFloatFields[] = {
    {"tempo min (Hz)", &loco::GaitDesc::tempo_min_hz, 0.05f, 10.0f},
    {"tempo max (Hz)", &loco::GaitDesc::tempo_max_hz, 0.05f, 10.0f},
    {"duty factor slow", &loco::GaitDesc::duty_factor_slow, 0.05f, 0.95f},
    {"duty factor fast", &loco::GaitDesc::duty_factor_fast, 0.05f, 0.95f},
    {"stride (x leg span)", &loco::GaitDesc::stride_scale, 0.05f, 4.0f},
    {"step height (x span)", &loco::GaitDesc::step_height_scale, 0.0f, 2.0f},
    {"feet spacing", &loco::GaitDesc::feet_spacing_scale, 0.3f, 2.0f},
};

bool samePattern(const loco::GaitDesc& a, const loco::GaitDesc& b) {
    return a.pattern == b.pattern && a.phase_offsets == b.phase_offsets;
}

// Which fields of `g` differ from `base` (for the dump and the header line).
int overrideCount(const loco::GaitDesc& g, const loco::GaitDesc& base) {
    int n = samePattern(g, base) ? 0 : 1;
    for (const FloatField& f : kFloatFields) n += g.*(f.field) != base.*(f.field);
    return n;
}

// `path` inside `dir` (both made absolute and normalised; symlinks resolved where they
// exist)?
bool isInside(const std::string& path, const std::string& dir) {
    if (dir.empty()) return false;
    std::error_code ec;
    const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
    const std::string ps = p.string(), ds = fs::path(dir).lexically_normal().string();
    return ps.size() > ds.size() && ps.compare(0, ds.size(), ds) == 0 &&
           (ps[ds.size()] == '/' || ds.back() == '/');
}

std::string workingFolder() {
    std::error_code ec;
    const fs::path cwd = fs::current_path(ec);
    return ec ? std::string(".") : cwd.string();
}

}  // namespace

void DemoApp::applyGaitEdit(GaitEdit edit, bool record) {
    std::string error;
    for (const auto& [id, g] : edit.after) {
        DemoCreature* dc = creature(id);
        if (!dc) continue;
        if (Status st = crowd_->setGait(id, g); !st) {
            error = st.error();
            continue;
        }
        dc->gait = g;
    }
    if (edit.species >= 0 && size_t(edit.species) < species_.size())
        species_[size_t(edit.species)].gait = edit.species_after;
    gait_status_ = error.empty() ? edit.what : edit.what + ": " + error;
    log(gait_status_);
    if (record && error.empty()) {
        undo_.push_back(std::move(edit));
        redo_.clear();
    }
}

void DemoApp::undo() {
    if (undo_.empty()) return;
    GaitEdit e = std::move(undo_.back());
    undo_.pop_back();
    GaitEdit back = e;
    std::swap(back.before, back.after);
    std::swap(back.species_before, back.species_after);
    back.what = "undo: " + e.what;
    applyGaitEdit(back, false);
    redo_.push_back(std::move(e));
}

void DemoApp::redo() {
    if (redo_.empty()) return;
    GaitEdit e = std::move(redo_.back());
    redo_.pop_back();
    GaitEdit again = e;
    again.what = "redo: " + e.what;
    applyGaitEdit(again, false);
    undo_.push_back(std::move(e));
}

void DemoApp::applyToSpecies(loco::CreatureId id) {
    DemoCreature* dc = creature(id);
    if (!dc) return;
    Species& sp = species_[size_t(dc->species)];
    const loco::GaitDesc old_default = sp.gait, new_default = dc->gait;
    GaitEdit e;
    e.what = "applied #" + std::to_string(id) + "'s gait to every " + sp.creature.name;
    e.species = dc->species;
    e.species_before = old_default;
    e.species_after = new_default;
    // Like a prefab: a creature follows the new default in every field where it followed
    // the old one; its own overrides stay.
    for (loco::CreatureId other : crowd_->ids()) {
        const DemoCreature& oc = creatures_[other];
        if (oc.species != dc->species) continue;
        loco::GaitDesc g = oc.gait;
        if (samePattern(g, old_default)) {
            g.pattern = new_default.pattern;
            g.phase_offsets = new_default.phase_offsets;
            g.name = new_default.name;
        }
        for (const FloatField& f : kFloatFields)
            if (g.*(f.field) == old_default.*(f.field)) g.*(f.field) = new_default.*(f.field);
        if (other == id) g = new_default;
        e.before.emplace_back(other, oc.gait);
        e.after.emplace_back(other, g);
    }
    applyGaitEdit(std::move(e), true);
}

void DemoApp::revertToSpecies(loco::CreatureId id) {
    DemoCreature* dc = creature(id);
    if (!dc) return;
    GaitEdit e;
    e.what = "#" + std::to_string(id) + " back to the species gait";
    e.before.emplace_back(id, dc->gait);
    e.after.emplace_back(id, species_[size_t(dc->species)].gait);
    applyGaitEdit(std::move(e), true);
}

void DemoApp::uiGait() {
    if (!beginPanel(Panel::kGait)) return;
    DemoCreature* dc = creature(selected_);
    if (!dc) {
        ImGui::TextWrapped(
            "Select a creature (select mode, key 1, then click it) to see and tune its own "
            "gait.");
        endPanel();
        return;
    }
    const loco::CreatureId id = selected_;
    Species& sp = species_[size_t(dc->species)];
    const loco::GaitDesc& base = sp.gait;
    loco::GaitDesc g = dc->gait;
    const loco::GaitDesc before = g;
    const int overrides = overrideCount(g, base);
    ImGui::Text("%s #%u", sp.creature.name.c_str(), id);
    ImGui::SameLine();
    if (overrides > 0)
        ImGui::TextColored(kOverrideColor, "%d field%s over the species default", overrides,
                           overrides > 1 ? "s" : "");
    else
        ImGui::TextDisabled("the species default");
    noteItem("gait/header");

    // A field that differs from the species default: coloured, with a revert button.
    std::string what;
    bool instant = false;  // a click edit (one undo step at once)
    auto tracked = [&](const char* label) {
        if (ImGui::IsItemActivated() && !pending_edit_) {
            pending_edit_ = GaitEdit{};
            pending_edit_->before.emplace_back(id, before);
        }
        if (ImGui::IsItemDeactivatedAfterEdit() && pending_edit_) {
            pending_edit_->what =
                std::string(label) + " of " + sp.creature.name + " #" + std::to_string(id);
            pending_edit_->after = {{id, g}};
            undo_.push_back(std::move(*pending_edit_));
            redo_.clear();
            pending_edit_.reset();
        }
    };
    const float revert_w = 56.0f;
    ImGui::PushItemWidth(-150.0f);
    {
        const bool over = !samePattern(g, base);
        ImGui::PushStyleColor(ImGuiCol_Text,
                              over ? kOverrideColor : ImGui::GetStyleColorVec4(ImGuiCol_Text));
        ImGui::TextUnformatted("pattern");
        ImGui::PopStyleColor();
        if (over) {
            ImGui::SameLine();
            if (ImGui::SmallButton("revert##pattern")) {
                g.pattern = base.pattern;
                g.phase_offsets = base.phase_offsets;
                g.name = base.name;
                what = "pattern of #" + std::to_string(id) + " reverted";
                instant = true;
            }
            if (ImGui::IsItemHovered())
                ImGui::SetTooltip("species default: %s", loco::gaitPatternName(base.pattern));
        }
        if (g.pattern == loco::GaitPattern::kExplicit) {
            ImGui::SameLine();
            ImGui::TextDisabled("(explicit offsets from the file)");
        }
        for (size_t k = 0; k < kPatterns.size(); ++k) {
            if (k > 0 && k != 3) ImGui::SameLine();
            const char* name = loco::gaitPatternName(kPatterns[k]);
            if (ImGui::RadioButton(name, g.pattern == kPatterns[k]) && g.pattern != kPatterns[k]) {
                g.pattern = kPatterns[k];
                g.name = name;
                g.phase_offsets.clear();
                what = "pattern of " + sp.creature.name + " #" + std::to_string(id) + ": " + name;
                instant = true;
            }
            noteItem(std::string("gait/pattern/") + name);
        }
    }
    bool dragged = false;
    for (const FloatField& f : kFloatFields) {
        float& v = g.*(f.field);
        const float b = base.*(f.field);
        const bool over = v != b;
        if (over) ImGui::PushStyleColor(ImGuiCol_Text, kOverrideColor);
        ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x - 150.0f - revert_w);
        dragged |= ImGui::SliderFloat(f.label, &v, f.lo, f.hi, "%.2f");
        if (over) ImGui::PopStyleColor();
        tracked(f.label);
        if (over) {
            ImGui::SameLine();
            ImGui::PushID(f.label);
            if (ImGui::SmallButton("revert")) {
                v = b;
                what = std::string(f.label) + " of #" + std::to_string(id) + " reverted";
                instant = true;
            }
            if (ImGui::IsItemHovered()) ImGui::SetTooltip("species default: %.2f", double(b));
            ImGui::PopID();
        }
    }
    ImGui::PopItemWidth();
    g.tempo_max_hz = std::max(g.tempo_max_hz, g.tempo_min_hz);
    g.duty_factor_fast = std::min(g.duty_factor_fast, g.duty_factor_slow);
    if (instant) {
        GaitEdit e;
        e.what = what;
        e.before.emplace_back(id, before);
        e.after.emplace_back(id, g);
        applyGaitEdit(std::move(e), true);
    } else if (dragged && !scene::sameGait(g, before)) {
        // Live while dragging; the undo step is recorded when the drag ends.
        if (Status st = crowd_->setGait(id, g); st) {
            dc->gait = g;
            gait_status_.clear();
        } else {
            gait_status_ = st.error();
        }
    }
    if (ImGui::Button("apply to species")) applyToSpecies(id);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip(
            "make this gait the %s default: every %s follows it where it has no "
            "override of its own",
            sp.creature.name.c_str(), sp.creature.name.c_str());
    noteItem("gait/apply to species");
    ImGui::SameLine();
    if (ImGui::Button("revert all")) revertToSpecies(id);
    ImGui::SameLine();
    ImGui::BeginDisabled(undo_.empty());
    if (ImGui::Button("undo")) undo();
    ImGui::EndDisabled();
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
        ImGui::SetTooltip("ctrl+Z%s%s", undo_.empty() ? "" : ": ",
                          undo_.empty() ? "" : undo_.back().what.c_str());
    ImGui::SameLine();
    ImGui::BeginDisabled(redo_.empty());
    if (ImGui::Button("redo")) redo();
    ImGui::EndDisabled();
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) ImGui::SetTooltip("ctrl+Y");
    if (!gait_status_.empty()) {
        ImGui::PushTextWrapPos(0.0f);
        ImGui::TextDisabled("%s", gait_status_.c_str());
        ImGui::PopTextWrapPos();
    }

    const loco::PoseView pv = crowd_->pose(id);
    ImGui::Text("now: tempo %.2f Hz, duty %.2f, %.2f m/s, %llu steps", double(pv.tempo_hz),
                double(pv.duty_factor), double(glm::length(pv.velocity_ws)),
                (unsigned long long)crowd_->stepsTaken(id));
    uiGaitFiles(*dc);

    ImGui::Separator();
    size_t same = 0;
    for (loco::CreatureId other : crowd_->ids()) same += creatures_[other].species == dc->species;
    ImGui::Text("species %s: every one (%zu)", sp.creature.name.c_str(), same);
    loco::CreatureDesc& cd = sp.creature;
    float turn_deg = cd.limits.max_turn_rate_radps * 180.0f / kPi;
    bool body_changed = false;
    ImGui::PushItemWidth(-150.0f);
    body_changed |= ImGui::SliderFloat("max speed (m/s)", &cd.limits.max_speed_mps, 0.01f, 5.0f,
                                       "%.2f", ImGuiSliderFlags_Logarithmic);
    if (ImGui::SliderFloat("turn rate (deg/s)", &turn_deg, 5.0f, 720.0f, "%.0f")) {
        cd.limits.max_turn_rate_radps = turn_deg * kPi / 180.0f;
        body_changed = true;
    }
    body_changed |= ImGui::SliderFloat("body height (m)", &cd.body.standing_height_m, 0.001f, 2.0f,
                                       "%.3f", ImGuiSliderFlags_Logarithmic);
    ImGui::PopItemWidth();
    if (body_changed) {
        Status st;
        for (loco::CreatureId other : crowd_->ids())
            if (creatures_[other].species == dc->species && st) st = crowd_->setCreature(other, cd);
        if (!st) {
            gait_file_status_ = st.error();
            log(gait_file_status_);
        }
    }
    if (ImGui::Button("save creature as...")) {
        prompt_ = PromptKind::kSaveCreature;
        prompt_dir_ = workingFolder();
        prompt_path_ = (fs::path(prompt_dir_) / (cd.name + ".json")).string();
        prompt_open_request_ = true;
    }
    endPanel();
}

void DemoApp::uiGaitFiles(DemoCreature& dc) {
    const Species& sp = species_[size_t(dc.species)];
    const bool modified = dc.gait_file.empty() ? !scene::sameGait(dc.gait, sp.gait)
                                               : !scene::sameGait(dc.gait, dc.gait_saved);
    ImGui::Separator();
    if (dc.gait_file.empty())
        ImGui::TextDisabled("gait: the species' (%s)", fs::path(sp.gait_path).filename().c_str());
    else
        ImGui::Text("gait file: %s", fs::path(dc.gait_file).filename().c_str());
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("%s", dc.gait_file.empty() ? sp.gait_path.c_str() : dc.gait_file.c_str());
    if (modified) {
        ImGui::SameLine();
        ImGui::TextColored(kModifiedColor, "modified");
    }
    const std::string cwd = workingFolder();
    const bool can_save = !dc.gait_file.empty() && !isInside(dc.gait_file, shipped_dir_);
    // The prompt always starts in the working folder, never in the shipped assets.
    auto prompt = [&](PromptKind kind) {
        prompt_ = kind;
        prompt_dir_ = cwd;
        prompt_path_ = kind == PromptKind::kSaveGait
                           ? (fs::path(cwd) / (sp.creature.name + "-" +
                                               loco::gaitPatternName(dc.gait.pattern) + ".json"))
                                 .string()
                           : cwd + "/";
        prompt_open_request_ = true;
    };
    if (ImGui::Button("save")) {
        if (can_save) {
            Status st = scene::saveGait(dc.gait, dc.gait_file);
            gait_file_status_ = st ? "saved " + dc.gait_file : st.error();
            if (st) dc.gait_saved = dc.gait;
            log(gait_file_status_);
        } else {
            prompt(PromptKind::kSaveGait);  // nothing of the user's yet: save as
        }
    }
    if (ImGui::IsItemHovered()) {
        if (can_save)
            ImGui::SetTooltip("over %s", dc.gait_file.c_str());
        else
            ImGui::SetTooltip("to a new file (save as)");
    }
    ImGui::SameLine();
    if (ImGui::Button("save as...")) prompt(PromptKind::kSaveGait);
    noteItem("gait/save as");
    ImGui::SameLine();
    if (ImGui::Button("open...")) prompt(PromptKind::kOpenGait);
    noteItem("gait/open");
    if (!gait_file_status_.empty()) {
        ImGui::PushTextWrapPos(0.0f);
        ImGui::TextDisabled("%s", gait_file_status_.c_str());
        ImGui::PopTextWrapPos();
    }
}

void DemoApp::uiPathPrompt() {
    if (prompt_ == PromptKind::kNone) return;
    if (prompt_open_request_) {
        ImGui::OpenPopup("file");
        prompt_open_request_ = false;
        ++prompt_serial_;
    }
    const ImGuiIO& io = ImGui::GetIO();
    ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x * 0.5f, io.DisplaySize.y * 0.5f),
                            ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
    ImGui::SetNextWindowSize(ImVec2(std::min(620.0f, io.DisplaySize.x - 20.0f), 0.0f));
    if (!ImGui::BeginPopupModal("file", nullptr, ImGuiWindowFlags_NoSavedSettings)) {
        if (!prompt_open_request_) prompt_ = PromptKind::kNone;
        return;
    }
    const char* title = prompt_ == PromptKind::kSaveGait   ? "Save the selected creature's gait as"
                        : prompt_ == PromptKind::kOpenGait ? "Open a gait for the selected creature"
                                                           : "Save the species' creature file as";
    ImGui::TextUnformatted(title);
    if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
    ImGui::SetNextItemWidth(-1.0f);
    // A new field each time the prompt opens: ImGui then selects its text when it takes the
    // keyboard, and typing replaces the suggestion (the same field again would keep the
    // cursor where the last edit left it).
    ImGui::PushID(prompt_serial_);
    bool accept = ImGui::InputText("##path", &prompt_path_, ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::PopID();
    noteItem("prompt/path");
    // The folder of what is typed, listed: folders, then .json files.
    {
        std::error_code ec;
        fs::path dir = fs::path(prompt_path_);
        if (!fs::is_directory(dir, ec)) dir = dir.parent_path();
        if (dir.empty() || !fs::is_directory(dir, ec)) dir = prompt_dir_;
        ImGui::PushTextWrapPos(0.0f);
        ImGui::TextDisabled("in %s", dir.string().c_str());
        ImGui::PopTextWrapPos();
        if (ImGui::BeginChild("entries", ImVec2(0, 180), true)) {
            std::vector<fs::directory_entry> entries;
            for (const auto& e : fs::directory_iterator(dir, ec)) {
                const bool json = e.path().extension() == ".json";
                if (e.is_directory(ec) || json) entries.push_back(e);
                if (entries.size() > 400) break;
            }
            std::sort(entries.begin(), entries.end(), [&](const auto& a, const auto& b) {
                return std::pair(!a.is_directory(ec), a.path().filename()) <
                       std::pair(!b.is_directory(ec), b.path().filename());
            });
            if (ImGui::Selectable("../")) prompt_path_ = dir.parent_path().string() + "/";
            for (const auto& e : entries) {
                const bool is_dir = e.is_directory(ec);
                const std::string name = e.path().filename().string() + (is_dir ? "/" : "");
                if (ImGui::Selectable(name.c_str(), false, ImGuiSelectableFlags_AllowDoubleClick)) {
                    if (is_dir) {
                        prompt_path_ = e.path().string() + "/";
                    } else {
                        prompt_path_ = e.path().string();
                        if (ImGui::IsMouseDoubleClicked(0)) accept = true;
                    }
                }
            }
        }
        ImGui::EndChild();
    }
    if (isInside(prompt_path_, shipped_dir_))
        ImGui::TextColored(kModifiedColor, "inside the shipped assets (%s)", shipped_dir_.c_str());
    accept |= ImGui::Button(prompt_ == PromptKind::kOpenGait ? "open" : "save");
    ImGui::SameLine();
    const bool cancel =
        ImGui::Button("cancel") || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape));
    if (cancel) {
        prompt_ = PromptKind::kNone;
        ImGui::CloseCurrentPopup();
    } else if (accept) {
        // Relative to the working folder (the field starts there; typing may replace it).
        std::error_code aec;
        const std::string path = prompt_path_.empty()
                                     ? prompt_path_
                                     : fs::absolute(prompt_path_, aec).lexically_normal().string();
        DemoCreature* dc = creature(selected_);
        std::error_code ec;
        if (prompt_ == PromptKind::kOpenGait) {
            auto g = scene::loadGait(path);
            if (!g) {
                gait_file_status_ = g.error();
            } else if (!dc) {
                gait_file_status_ = "nothing selected to give " + path + " to";
            } else {
                GaitEdit e;
                e.what = "opened " + path + " for #" + std::to_string(selected_);
                e.before.emplace_back(selected_, dc->gait);
                e.after.emplace_back(selected_, *g);
                applyGaitEdit(std::move(e), true);
                if (scene::sameGait(dc->gait, *g)) {
                    dc->gait_file = path;
                    dc->gait_saved = *g;
                    gait_file_status_ = "opened " + path;
                } else {
                    gait_file_status_ = gait_status_;
                }
            }
            log(gait_file_status_);
        } else if (fs::is_directory(path, ec) || path.empty() || path.back() == '/') {
            gait_file_status_ =
                (path.empty() ? std::string("\"\"") : path) + ": a folder; name a file";
            log(gait_file_status_);
        } else if (isInside(path, shipped_dir_) && fs::exists(path, ec)) {
            overwrite_path_ = path;  // asks first (uiOverwritePrompt)
            overwrite_kind_ = prompt_;
        } else {
            overwrite_path_ = path;
            overwrite_kind_ = prompt_;
            uiOverwritePrompt();  // writes at once: nothing shipped is at stake
        }
        prompt_ = PromptKind::kNone;
        ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
}

void DemoApp::uiOverwritePrompt() {
    if (overwrite_path_.empty()) return;
    auto write = [&] {
        DemoCreature* dc = creature(selected_);
        Status st;
        if (overwrite_kind_ == PromptKind::kSaveCreature) {
            if (dc)
                st = scene::saveCreature(species_[size_t(dc->species)].creature, overwrite_path_);
            else
                st = Error{"nothing selected"};
        } else if (dc) {
            st = scene::saveGait(dc->gait, overwrite_path_);
            if (st) {
                dc->gait_file = overwrite_path_;
                dc->gait_saved = dc->gait;
            }
        } else {
            st = Error{"nothing selected"};
        }
        gait_file_status_ = st ? "saved " + overwrite_path_ : st.error();
        log(gait_file_status_);
        overwrite_path_.clear();
    };
    std::error_code ec;
    if (!isInside(overwrite_path_, shipped_dir_) || !fs::exists(overwrite_path_, ec)) {
        write();
        return;
    }
    if (!ImGui::IsPopupOpen("overwrite a shipped asset?"))
        ImGui::OpenPopup("overwrite a shipped asset?");
    if (ImGui::BeginPopupModal(
            "overwrite a shipped asset?", nullptr,
            ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings)) {
        ImGui::Text("%s", overwrite_path_.c_str());
        ImGui::Text("is shipped with tarsus (in %s).", shipped_dir_.c_str());
        ImGui::TextUnformatted("Overwrite it? Every scene that uses it changes.");
        if (ImGui::Button("overwrite")) {
            write();
            ImGui::CloseCurrentPopup();
        }
        noteItem("overwrite/yes");
        ImGui::SameLine();
        if (ImGui::Button("cancel") || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape))) {
            gait_file_status_ = "not saved: " + overwrite_path_ + " is a shipped asset";
            log(gait_file_status_);
            overwrite_path_.clear();
            ImGui::CloseCurrentPopup();
        }
        noteItem("overwrite/no");
        ImGui::EndPopup();
    }
}

}  // namespace tarsus::demo
