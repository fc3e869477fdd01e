// gltf::Recorder: walks exported to glTF and read back by readers tarsus did not write.
// The Khronos glTF-Validator must report no error on every file; assimp must find the
// nodes, joints and animation the export says it wrote, and every joint sampled from
// assimp's copy of the animation must be where tarsus had it (1 mm; reduced files:
// within their stated tolerance).

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "readers.h"
#include "tarsus/gltf/keyframes.h"
#include "tarsus/gltf/recorder.h"
#include "walk.h"

namespace {

using namespace tarsus;
using namespace tarsus::gltf;
using namespace tarsus::gltf::test;

// The GLB's JSON chunk, to count what the file says it holds.
nlohmann::json glbJson(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE(bytes.size() > 20);
    uint32_t len = 0;
    std::memcpy(&len, bytes.data() + 12, 4);
    return nlohmann::json::parse(bytes.substr(20, len));
}

// Largest distance between assimp's sampled joints and tarsus's, over the given frames.
// unit: meter
float maxJointError(const AssimpFile& af, const Walk& w,
                    const std::vector<loco::CreatureDesc>& descs, size_t frame_step) {
    float worst = 0.0f;
    for (size_t f = 0; f < w.times_s.size(); f += frame_step) {
        for (size_t c = 0; c < w.ids.size(); ++c) {
            const PoseSample& s = w.poses[f][c];
            if (s.body_ws.empty()) continue;
            const loco::CreatureDesc& d = descs[c];
            const std::string& pre = w.names[c];
            for (size_t k = 0; k < s.body_ws.size(); ++k) {
                const std::string n = s.body_ws.size() == 1 ? "body" : "body_" + std::to_string(k);
                worst = std::max(
                    worst, glm::length(af.position(pre + "/" + n, w.times_s[f]) - s.body_ws[k]));
            }
            for (size_t l = 0; l < s.legs_ws.size(); ++l) {
                const std::string leg = pre + "/leg_" + d.legs[l].name;
                const auto& j = s.legs_ws[l];
                const size_t nb = j.size() - 1;
                worst = std::max(worst, glm::length(af.position(leg, w.times_s[f]) - j[0]));
                for (size_t k = 0; k < nb; ++k)
                    worst = std::max(worst, glm::length(af.position(leg + "/" + legBoneName(k, nb),
                                                                    w.times_s[f]) -
                                                        j[k]));
                worst =
                    std::max(worst, glm::length(af.position(leg + "/foot", w.times_s[f]) - j[nb]));
            }
        }
    }
    return worst;
}

std::set<int> animatedNodes(const nlohmann::json& j) {
    std::set<int> s;
    for (const auto& c : j["animations"][0]["channels"]) s.insert(c["target"]["node"].get<int>());
    return s;
}

}  // namespace

TEST_CASE("Recorder writes walks that the Khronos validator and assimp read back",
          "[gltf][export]") {
    const std::vector<std::vector<std::string>> mixes = {
        {"spider", "crab"}, {"centipede", "robot5"}, {"ant", "harvestman", "mite"}};
    for (uint64_t seed = 1; seed <= 3; ++seed) {
        const auto& mix = mixes[(seed - 1) % mixes.size()];
        std::vector<std::pair<loco::CreatureDesc, loco::GaitDesc>> cs;
        std::vector<loco::CreatureDesc> descs;
        for (const std::string& name : mix) {
            cs.push_back({shippedCreature(name), shippedGait(shippedCreature(name).default_gait)});
            descs.push_back(cs.back().first);
        }
        SECTION("every frame kept: joints within 1 mm, seed " + std::to_string(seed)) {
            const std::string path = outDir() + "/walk-" + std::to_string(seed) + ".glb";
            const Walk w = recordWalk(cs, seed, 90, path, {}, [](int, loco::Crowd&) {});
            const Validation v = khronosValidate(path);
            INFO(v.text);
            CHECK(v.errors == 0);
            CHECK(v.warnings == 0);
            CHECK(v.animations == 1);
            CHECK(v.skins);
            const AssimpFile af(path);
            // assimp adds one root node above a scene with several roots.
            CHECK((af.node_count == w.stats.nodes || af.node_count == w.stats.nodes + 1));
            CHECK(af.bone_count == w.stats.joints);
            size_t expected_joints = 0;
            for (const auto& d : descs) {
                expected_joints += d.body.segment_count;
                for (const auto& l : d.legs) expected_joints += l.segments.size() + 2;
            }
            CHECK(w.stats.joints == expected_joints);
            REQUIRE(af.scene->mNumAnimations == 1);
            CHECK(af.channels.size() == animatedNodes(glbJson(path)).size());
            CHECK(w.stats.frames == 91);
            const float err = maxJointError(af, w, descs, 3);
            INFO("max joint error " << err * 1e3f << " mm");
            CHECK(err < 1e-3f);
        }
        SECTION("reduced keys: joints within the stated tolerance, seed " + std::to_string(seed)) {
            const float tol_mm = 0.5f * float(seed);
            const std::string path = outDir() + "/walk-reduced-" + std::to_string(seed) + ".glb";
            ExportSettings s;
            s.tolerance_mm = tol_mm;
            const Walk w = recordWalk(cs, seed, 90, path, s, [](int, loco::Crowd&) {});
            CHECK(w.stats.keys < w.stats.keys_unreduced);
            const Validation v = khronosValidate(path);
            INFO(v.text);
            CHECK(v.errors == 0);
            CHECK(v.warnings == 0);
            const AssimpFile af(path);
            const float err = maxJointError(af, w, descs, 1);
            INFO("max joint error " << err * 1e3f << " mm, tolerance " << tol_mm << " mm; keys "
                                    << w.stats.keys << " of " << w.stats.keys_unreduced);
            // The tolerance, plus float rounding of world positions several metres out.
            CHECK(err <= tol_mm * 1e-3f + 2e-5f);
        }
    }
}

TEST_CASE("Recorder: .gltf text files, creatures spawned and removed while recording",
          "[gltf][export]") {
    const auto spider = shippedCreature("spider");
    const auto tripod = shippedGait("tripod");
    SECTION("a .gltf (JSON, buffer embedded) passes the validator and reads back") {
        const std::string path = outDir() + "/walk.gltf";
        const Walk w = recordWalk({{spider, tripod}}, 5, 30, path, {}, [](int, loco::Crowd&) {});
        const Validation v = khronosValidate(path);
        INFO(v.text);
        CHECK(v.errors == 0);
        CHECK(v.warnings == 0);
        const AssimpFile af(path);
        CHECK(maxJointError(af, w, {spider}, 5) < 1e-3f);
    }
    SECTION("late and removed creatures are hidden outside their frames") {
        const std::string path = outDir() + "/walk-late.glb";
        const world::AnalyticGround ground = world::AnalyticGround::plane();
        loco::Crowd crowd(ground, {});
        Recorder rec;
        rec.start(path);
        auto a = crowd.spawn(spider, tripod, {vec3(0.0f), 0.0f, vec3(0, 1, 0)});
        REQUIRE(a.ok());
        std::optional<loco::CreatureId> b;
        for (int f = 0; f <= 60; ++f) {
            if (f == 20) {
                auto id = crowd.spawn(spider, tripod, {vec3(1.0f, 0, 0), 0.0f, vec3(0, 1, 0)});
                REQUIRE(id.ok());
                b = *id;
            }
            if (f == 40) crowd.remove(*a);
            crowd.step(1.0f / 60.0f);
            rec.recordFrame(crowd, f / 60.0);
        }
        auto st = rec.stop();
        REQUIRE(st.ok());
        CHECK(st->creatures == 2);
        const Validation v = khronosValidate(path);
        INFO(v.text);
        CHECK(v.errors == 0);
        CHECK(v.warnings == 0);
        const AssimpFile af(path);
        // Scale keys: a from 1 to 0 at its end, b from 0 to 1 at its start.
        const auto sa = af.channels.at("spider_" + std::to_string(*a) + "/body");
        const auto sb = af.channels.at("spider_" + std::to_string(*b) + "/body");
        REQUIRE(sa->mNumScalingKeys >= 2);
        REQUIRE(sb->mNumScalingKeys >= 2);
        CHECK(sa->mScalingKeys[0].mValue.x == 1.0f);
        CHECK(sa->mScalingKeys[sa->mNumScalingKeys - 1].mValue.x == 0.0f);
        CHECK(sb->mScalingKeys[0].mValue.x == 0.0f);
        CHECK(sb->mScalingKeys[sb->mNumScalingKeys - 1].mValue.x == 1.0f);
    }
    SECTION("an empty recording and an unwritable path are refused, naming the file") {
        Recorder rec;
        rec.start(outDir() + "/empty.glb");
        auto st = rec.stop();
        REQUIRE(!st.ok());
        CHECK(st.error().find("empty.glb") != std::string::npos);
        // A file already there survives a failed save.
        const std::string keep = outDir() + "/keep.glb";
        { std::ofstream(keep) << "old"; }
        const world::AnalyticGround ground = world::AnalyticGround::plane();
        loco::Crowd crowd(ground, {});
        REQUIRE(crowd.spawn(spider, tripod, {vec3(0.0f), 0.0f, vec3(0, 1, 0)}).ok());
        rec.start(outDir() + "/no-such-folder/x.glb");
        rec.recordFrame(crowd, 0.0);
        auto bad = rec.stop();
        REQUIRE(!bad.ok());
        CHECK(bad.error().find("no-such-folder/x.glb") != std::string::npos);
        CHECK(bad.error().find('\n') == std::string::npos);
        std::ifstream in(keep);
        std::string text;
        in >> text;
        CHECK(text == "old");
    }
}

TEST_CASE("reduceVec3Keys and reduceQuatKeys keep every sample within the tolerance",
          "[gltf][keyframes]") {
    for (uint64_t seed = 1; seed <= 40; ++seed) {
        Rng rng(seed);
        const uint32_t n = 2 + rng.below(400);
        std::vector<float> t(n);
        std::vector<vec3> v(n);
        std::vector<quat> q(n);
        float time = 0.0f;
        vec3 p(0.0f), vel(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        float angle = 0.0f;
        const vec3 axis =
            glm::normalize(vec3(rng.uniform(-1, 1), rng.uniform(0.1f, 1), rng.uniform(-1, 1)));
        for (uint32_t i = 0; i < n; ++i) {
            time += rng.uniform(0.005f, 0.05f);
            t[i] = time;
            // Smooth runs and jumps, as gaits have.
            if (rng.below(20) == 0)
                vel = vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
            p += vel * 0.01f;
            v[i] = p;
            angle += rng.uniform(-0.05f, 0.1f);
            q[i] = glm::angleAxis(angle, axis);
        }
        const float tol = rng.uniform(1e-4f, 1e-2f);
        SECTION("vectors and rotations, seed " + std::to_string(seed)) {
            const auto kv = reduceVec3Keys(t, v, tol);
            const auto kq = reduceQuatKeys(t, q, tol);
            for (const auto* keys : {&kv, &kq}) {
                REQUIRE(keys->size() >= 2);
                CHECK(keys->front() == 0);
                CHECK(keys->back() == n - 1);
                for (size_t i = 1; i < keys->size(); ++i) CHECK((*keys)[i] > (*keys)[i - 1]);
            }
            for (size_t s = 0; s + 1 < kv.size(); ++s)
                for (uint32_t k = kv[s] + 1; k < kv[s + 1]; ++k) {
                    const float u = (t[k] - t[kv[s]]) / (t[kv[s + 1]] - t[kv[s]]);
                    CHECK(glm::length(glm::mix(v[kv[s]], v[kv[s + 1]], u) - v[k]) <= tol * 1.0001f);
                }
            for (size_t s = 0; s + 1 < kq.size(); ++s)
                for (uint32_t k = kq[s] + 1; k < kq[s + 1]; ++k) {
                    const float u = (t[k] - t[kq[s]]) / (t[kq[s + 1]] - t[kq[s]]);
                    CHECK(quatAngle(glm::slerp(q[kq[s]], q[kq[s + 1]], u), q[k]) <=
                          tol * 1.001f + 1e-6f);
                }
            // A straight line at constant speed needs its two ends only.
            std::vector<vec3> line(n);
            for (uint32_t i = 0; i < n; ++i) line[i] = vel * t[i];
            CHECK(reduceVec3Keys(t, line, 1e-4f).size() == 2);
        }
    }
}
