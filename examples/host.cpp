// A host program on an installed tarsus: a world from a mesh file, four spiders walking
// up the playground's ramp to a goal, their poses read every frame as a renderer would.
#include <cstdio>
#include <vector>

#include "tarsus/locomotion/crowd.h"
#include "tarsus/scene/assets.h"
#include "tarsus/world/mesh_io.h"
#include "tarsus/world/world.h"

using namespace tarsus;

int fail(const std::string& what) {
    std::fprintf(stderr, "tarsus-example-host: %s\n", what.c_str());
    return 1;
}

int main(int argc, char** argv) {
    // The assets: a folder given on the command line, else those of the install
    // (TARSUS_ASSETS_DIR comes from find_package(tarsus), see CMakeLists.txt).
    auto assets = scene::findAssetsDir(argc > 1 ? argv[1] : TARSUS_ASSETS_DIR);
    if (!assets) return fail(assets.error());
    auto mesh = world::loadMesh(*assets + "/terrains/playground-32m.ply");
    if (!mesh) return fail(mesh.error());
    world::World world;
    if (Status s = world.setTerrain(mesh->mesh); !s) return fail(s.error());
    world.commit();
    auto ground = [&](float x, float z) {  // the terrain's surface under (x, z)
        return world.raycast({vec3(x, 100.0f, z), vec3(0, -1, 0), 200.0f}).point_ws;
    };

    auto spider = scene::loadCreatureRef("spider", ".", *assets);
    if (!spider) return fail(spider.error());
    auto gait = scene::loadGaitRef(spider->default_gait, ".", *assets);
    if (!gait) return fail(gait.error());
    loco::Crowd crowd(world, loco::CrowdSettings{});
    std::vector<loco::CreatureId> ids;
    for (int i = 0; i < 4; ++i) {
        const float z = -3.0f + 2.0f * float(i);
        auto id = crowd.spawn(*spider, *gait, {ground(-10.0f, z), 0.5f * kPi, vec3(0, 1, 0)});
        if (!id) return fail(id.error());
        crowd.setGoal(*id, ground(-6.0f, z));  // 4 m up the ramp
        ids.push_back(*id);
    }

    size_t planted_feet = 0;  // summed over frames: what a renderer would see planted
    for (int frame = 0; frame < 600; ++frame) {  // 10 s at 60 Hz
        world.update(float(frame) / 60.0f);      // scripted obstacles, if any
        world.commit();
        crowd.step(1.0f / 60.0f);  // every creature, in parallel
        for (loco::CreatureId id : ids) {
            const loco::PoseView pose = crowd.pose(id);  // body transforms, joints per leg
            for (size_t leg = 0; leg < pose.leg_count; ++leg)
                planted_feet += pose.leg(leg).in_stance;
        }
    }
    bool arrived = true;
    for (loco::CreatureId id : ids) {
        const vec3 p = crowd.position(id);
        std::printf("spider %u at (%.2f, %.2f, %.2f)\n", id, p.x, p.y, p.z);
        arrived &= p.x > -6.5f;
    }
    const loco::Metrics m = crowd.metrics();
    std::printf("%zu planted feet seen, %llu steps, penetration %.2f mm, %llu NaN\n", planted_feet,
                (unsigned long long)m.steps_taken, m.penetration_mm_max,
                (unsigned long long)m.nan_count);
    return arrived && m.nan_count == 0 ? 0 : 1;
}
