/* A C host on an installed tarsus's C API (libtarsus_c.so, pkg-config tarsus-c): a
   world from triangles (a gentle slope), a spider walking 3 m to a goal, its feet read
   into caller-owned arrays every frame. The library finds the installed assets itself. */
#include <stdio.h>
#include <stdlib.h>

#include "tarsus/c/tarsus.h"

#define N 41 /* grid vertices per side, 0.5 m apart */

static int check(tarsus_status s) {
    if (s != TARSUS_OK) fprintf(stderr, "tarsus-example-c: %s\n", tarsus_last_error());
    return s == TARSUS_OK;
}

int main(void) {
    static float positions[N * N * 3];
    static uint32_t indices[(N - 1) * (N - 1) * 6];
    uint32_t t = 0;
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) { /* row i along z, column j along x; 5 % slope up +x */
            float* p = positions + 3 * (i * N + j);
            p[0] = 0.5f * (float)j - 10.0f, p[1] = 0.05f * p[0], p[2] = 0.5f * (float)i - 10.0f;
            if (i < N - 1 && j < N - 1) { /* two triangles, counter-clockwise from above */
                const uint32_t a = (uint32_t)(i * N + j), b = a + 1, c = a + N, d = c + 1;
                const uint32_t quad[6] = {a, c, b, b, c, d};
                for (int k = 0; k < 6; ++k) indices[t++] = quad[k];
            }
        }
    tarsus_world* world = NULL;
    tarsus_creature* spider = NULL;
    tarsus_gait* gait = NULL;
    tarsus_crowd* crowd = NULL;
    tarsus_creature_id id;
    tarsus_spawn_desc at;
    if (!check(tarsus_world_create(positions, N * N, indices, t / 3, NULL, &world)) ||
        !check(tarsus_creature_load("spider", &spider)) ||
        !check(tarsus_gait_load("tripod", &gait)) ||
        !check(tarsus_crowd_create(world, NULL, &crowd)) ||
        !check(tarsus_spawn_desc_init(&at, sizeof at)))
        return 1;
    at.position_ws[0] = -1.5f, at.heading_rad = 1.5708f; /* facing +x */
    const float goal[3] = {1.5f, 0.075f, 0.0f};
    if (!check(tarsus_crowd_spawn(crowd, spider, gait, &at, &id)) ||
        !check(tarsus_crowd_set_goal(crowd, id, goal)))
        return 1;

    tarsus_pose_layout layout = {sizeof layout};
    if (!check(tarsus_crowd_pose_layout(crowd, id, &layout))) return 1;
    float* joints = malloc(3 * sizeof(float) * layout.joint_count);
    tarsus_pose pose = {sizeof pose};
    pose.joint_positions_ws = joints, pose.joint_capacity = layout.joint_count;
    for (int frame = 0; frame < 600; ++frame) /* 10 s at 60 Hz */
        if (!check(tarsus_crowd_step(crowd, 1.0f / 60.0f)) ||
            !check(tarsus_crowd_read_pose(crowd, id, &pose)))
            return 1;
    tarsus_metrics m = {sizeof m};
    tarsus_creature_state state = {sizeof state};
    if (!check(tarsus_crowd_metrics(crowd, &m)) ||
        !check(tarsus_crowd_creature_state(crowd, id, &state)))
        return 1;
    printf("tarsus %s: spider at (%.2f, %.2f, %.2f), last foot at (%.2f, %.2f, %.2f), %llu steps\n",
           tarsus_version(), state.position_ws[0], state.position_ws[1], state.position_ws[2],
           joints[3 * layout.joint_count - 3], joints[3 * layout.joint_count - 2],
           joints[3 * layout.joint_count - 1], (unsigned long long)m.steps_taken);
    const int arrived = state.position_ws[0] > 1.0f && m.nan_count == 0;
    free(joints);
    tarsus_crowd_destroy(crowd), tarsus_gait_destroy(gait), tarsus_creature_destroy(spider);
    tarsus_world_destroy(world);
    return arrived ? 0 : 1;
}
