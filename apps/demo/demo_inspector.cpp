// The per-leg inspector of the selected creature: from its pose (Crowd::pose, one
// LegPoseView per leg) and its description: phase, stance or swing and swing progress,
// reach used (hip to IK target over the leg's length), IK error (foot to target after
// the solve), why its last footstep plan refused candidates, and the target itself.
#include <imgui.h>

#include <algorithm>
#include <string>
#include <utility>

#include "demo_app.h"

namespace tarsus::demo {

void DemoApp::uiInspector() {
    if (!beginPanel(Panel::kInspector)) return;
    DemoCreature* dc = creature(selected_);
    if (!dc || !crowd_->contains(selected_)) {
        ImGui::TextWrapped("Select a creature to see each leg's state.");
        endPanel();
        return;
    }
    const auto& c = species_[size_t(dc->species)].creature;
    const loco::PoseView pv = crowd_->pose(selected_);
    ImGui::Text("%s #%u: %zu legs, LOD %s", c.name.c_str(), selected_, pv.leg_count,
                pv.lod == loco::LodLevel::kFull      ? "full"
                : pv.lod == loco::LodLevel::kReduced ? "reduced"
                : pv.lod == loco::LodLevel::kCoarse  ? "coarse"
                                                     : "off-screen");
    const vec3 at = crowd_->position(selected_);
    ImGui::Text("body at (%.2f, %.2f, %.2f) m", double(at.x), double(at.y), double(at.z));
    if (dc->goal_ws) {
        ImGui::SameLine();
        ImGui::Text(", goal %.2f m away", double(glm::length(*dc->goal_ws - at)));
    }
    const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV |
                                  ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingFixedFit;
    if (ImGui::BeginTable("legs", 7, flags, ImVec2(0, ImGui::GetContentRegionAvail().y - 22))) {
        ImGui::TableSetupScrollFreeze(0, 1);
        ImGui::TableSetupColumn("leg");
        ImGui::TableSetupColumn("phase");
        ImGui::TableSetupColumn("state");
        ImGui::TableSetupColumn("reach");
        ImGui::TableSetupColumn("IK err");
        ImGui::TableSetupColumn("last plan refused");
        ImGui::TableSetupColumn("target (m)", ImGuiTableColumnFlags_WidthStretch);
        ImGui::TableHeadersRow();
        for (size_t i = 0; i < pv.leg_count && i < c.legs.size(); ++i) {
            const loco::LegPoseView leg = pv.leg(i);
            float length = 0.0f;
            for (const auto& seg : c.legs[i].segments) length += seg.length_m;
            const vec3 hip = leg.joints_ws.empty() ? leg.target_ws : leg.joints_ws.front();
            const vec3 foot = leg.joints_ws.empty() ? leg.target_ws : leg.joints_ws.back();
            const float reach = length > 0.0f ? glm::length(leg.target_ws - hip) / length : 0.0f;
            const float err_mm = glm::length(foot - leg.target_ws) * 1000.0f;
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(c.legs[i].name.c_str());
            ImGui::TableNextColumn();
            ImGui::Text("%.2f", double(leg.phase));
            ImGui::TableNextColumn();
            if (leg.in_stance)
                ImGui::TextUnformatted("stance");
            else
                ImGui::Text("swing %2.0f%%", double(leg.swing_progress * 100.0f));
            ImGui::TableNextColumn();
            if (reach > 1.0f)
                ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%3.0f%%", double(reach * 100));
            else
                ImGui::Text("%3.0f%%", double(reach * 100.0f));
            ImGui::TableNextColumn();
            ImGui::Text("%.1f mm", double(err_mm));
            ImGui::TableNextColumn();
            const loco::RejectCounts& r = leg.last_plan_rejected;
            const std::pair<const char*, int> reasons[] = {
                {"gap", r.gap},        {"forbidden", r.forbidden}, {"steep", r.steep},
                {"reach", r.reach},    {"feet", r.foot_circle},    {"side", r.side},
                {"arc", r.trajectory}, {"shin", r.shin},           {"knee", r.knee},
                {"hazard", r.hazard}};
            std::string refused;
            for (const auto& [name, n] : reasons)
                if (n > 0)
                    refused +=
                        (refused.empty() ? "" : " ") + std::string(name) + " " + std::to_string(n);
            ImGui::TextUnformatted(refused.empty() ? "-" : refused.c_str());
            ImGui::TableNextColumn();
            ImGui::Text("%.2f %.2f %.2f", double(leg.target_ws.x), double(leg.target_ws.y),
                        double(leg.target_ws.z));
        }
        ImGui::EndTable();
    }
    ImGui::TextDisabled("reach: hip to target over leg length; %zu joints per leg",
                        pv.leg_count ? pv.leg(0).joints_ws.size() : size_t(0));
    endPanel();
}

}  // namespace tarsus::demo
