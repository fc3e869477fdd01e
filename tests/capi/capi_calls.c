/* tarsus's C API used from C (compiled as C99, -Wpedantic): a spider walked to a goal on
   a terrain given as triangles, every kind of bad call, the struct_size rules and handle
   lifetimes. The Catch2 driver (capi_test.cpp) checks what these functions report. */

#include "capi_calls.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GRID 81     /* vertices per side of the terrain grid */
#define CELL_M 0.1f /* grid spacing. unit: meter */
#define DT_S (1.0f / 60.0f)
#define FRAMES 600 /* 10 s */
#define MAX_LEGS 16

static const float kPi = 3.14159265f;

/* A flat 20 m square of two triangles, for the calls that need any world. */
static const float kFlat[12] = {-10, 0, -10, 10, 0, -10, -10, 0, 10, 10, 0, 10};
static const uint32_t kFlatTriangles[6] = {0, 2, 1, 1, 2, 3};

static tarsus_status flatWorld(tarsus_world** out) {
    return tarsus_world_create(kFlat, 4, kFlatTriangles, 2, NULL, out);
}

/* A small deterministic generator (xorshift64*), for the start, heading and hill phase. */
static double uniform(uint64_t* state, double lo, double hi) {
    *state ^= *state >> 12, *state ^= *state << 25, *state ^= *state >> 27;
    const uint64_t r = *state * 0x2545F4914F6CDD1DULL;
    return lo + (hi - lo) * (double)(r >> 11) / 9007199254740992.0;
}

typedef struct terrain {
    float amplitude_m, wavelength_m, phase_x, phase_z;
} terrain;

static float height(const terrain* t, float x, float z) {
    if (t->amplitude_m == 0.0f) return 0.0f;
    const float k = 2.0f * kPi / t->wavelength_m;
    return t->amplitude_m * sinf(k * x + t->phase_x) * cosf(k * z + t->phase_z);
}

/* The grid of `t`, centred on the origin, as a world. */
static tarsus_status makeWorld(const terrain* t, tarsus_world** out) {
    static float positions[GRID * GRID * 3];
    static uint32_t indices[(GRID - 1) * (GRID - 1) * 6];
    const float half = 0.5f * CELL_M * (GRID - 1);
    uint32_t n = 0;
    for (int i = 0; i < GRID; ++i)
        for (int j = 0; j < GRID; ++j) {
            float* p = positions + 3 * (i * GRID + j);
            p[0] = CELL_M * (float)j - half;
            p[2] = CELL_M * (float)i - half;
            p[1] = height(t, p[0], p[2]);
            if (i < GRID - 1 && j < GRID - 1) {
                const uint32_t a = (uint32_t)(i * GRID + j), b = a + 1, c = a + GRID, d = c + 1;
                const uint32_t quad[6] = {a, c, b, b, c, d}; /* counter-clockwise from +y */
                memcpy(indices + n, quad, sizeof quad);
                n += 6;
            }
        }
    return tarsus_world_create(positions, GRID * GRID, indices, n / 3, NULL, out);
}

static int failed(tarsus_status s, capi_walk* out) {
    if (s == TARSUS_OK) return 0;
    out->status = s;
    snprintf(out->error, sizeof out->error, "%s", tarsus_last_error());
    return 1;
}

void capi_walk_spider(uint64_t seed, int hills, capi_walk* out) {
    tarsus_world* world = NULL;
    tarsus_creature* spider = NULL;
    tarsus_gait* gait = NULL;
    tarsus_crowd* crowd = NULL;
    tarsus_creature_desc desc;
    tarsus_crowd_desc settings;
    tarsus_spawn_desc at;
    tarsus_pose_layout layout;
    tarsus_pose pose;
    tarsus_creature_state state;
    tarsus_creature_id id = TARSUS_NO_CREATURE;
    float* joints = NULL;
    uint8_t stance[MAX_LEGS], was_swinging[MAX_LEGS] = {0};
    uint32_t touchdowns[MAX_LEGS] = {0};
    float span = 0.0f, goal[3];
    uint64_t rng = seed * 7919u + 13u;
    terrain t = {0.0f, 1.0f, 0.0f, 0.0f};
    memset(out, 0, sizeof *out);
    out->finite = 1;

    if (failed(tarsus_creature_load("spider", &spider), out)) goto done;
    desc.struct_size = sizeof desc;
    if (failed(tarsus_creature_get_desc(spider, &desc), out)) goto done;
    if (failed(tarsus_gait_load(desc.default_gait, &gait), out)) goto done;
    if (failed(tarsus_creature_leg_span(spider, &span), out)) goto done;
    if (hills) {
        t.amplitude_m = desc.standing_height_m;
        t.wavelength_m = 8.0f * span;
        t.phase_x = (float)uniform(&rng, 0.0, 2.0 * kPi);
        t.phase_z = (float)uniform(&rng, 0.0, 2.0 * kPi);
    }
    if (failed(makeWorld(&t, &world), out)) goto done;
    if (failed(tarsus_crowd_desc_init(&settings, sizeof settings), out)) goto done;
    settings.seed = seed;
    if (failed(tarsus_crowd_create(world, &settings, &crowd), out)) goto done;

    {
        /* As the C++ shipped-creature test: the goal 12 spans away, or 35 % of what the
           top speed covers in the run; start a little off the x axis facing about +x. */
        const float d = fminf(12.0f * span, 0.35f * desc.max_speed_mps * FRAMES * DT_S);
        const float z = (float)uniform(&rng, -0.5, 0.5) * span;
        if (failed(tarsus_spawn_desc_init(&at, sizeof at), out)) goto done;
        at.position_ws[0] = -0.5f * d;
        at.position_ws[1] = height(&t, -0.5f * d, z);
        at.position_ws[2] = z;
        at.heading_rad = 0.5f * kPi + (float)uniform(&rng, -0.3, 0.3);
        goal[0] = 0.5f * d, goal[1] = height(&t, 0.5f * d, z), goal[2] = z;
    }
    if (failed(tarsus_crowd_spawn(crowd, spider, gait, &at, &id), out)) goto done;
    if (failed(tarsus_crowd_set_goal(crowd, id, goal), out)) goto done;

    layout.struct_size = sizeof layout;
    if (failed(tarsus_crowd_pose_layout(crowd, id, &layout), out)) goto done;
    out->leg_count = layout.leg_count;
    if (layout.leg_count > MAX_LEGS) {
        out->status = TARSUS_ERROR_INTERNAL;
        snprintf(out->error, sizeof out->error, "more legs than the test holds");
        goto done;
    }
    joints = malloc(3 * sizeof(float) * layout.joint_count);
    memset(&pose, 0, sizeof pose);
    pose.struct_size = sizeof pose;
    pose.joint_positions_ws = joints;
    pose.joint_capacity = layout.joint_count;
    pose.leg_in_stance = stance;
    pose.leg_capacity = MAX_LEGS;

    state.struct_size = sizeof state;
    if (failed(tarsus_crowd_creature_state(crowd, id, &state), out)) goto done;
    out->start_distance_m = hypotf(state.position_ws[0] - goal[0], state.position_ws[2] - goal[2]);
    for (int f = 0; f < FRAMES; ++f) {
        if (failed(tarsus_crowd_step(crowd, DT_S), out)) goto done;
        if (failed(tarsus_crowd_read_pose(crowd, id, &pose), out)) goto done;
        for (uint32_t i = 0; i < layout.leg_count; ++i) {
            if (was_swinging[i] && stance[i]) ++touchdowns[i];
            was_swinging[i] = !stance[i];
        }
        for (uint32_t j = 0; j < 3 * layout.joint_count; ++j)
            if (!isfinite(joints[j])) out->finite = 0;
    }
    if (failed(tarsus_crowd_creature_state(crowd, id, &state), out)) goto done;
    out->end_distance_m = hypotf(state.position_ws[0] - goal[0], state.position_ws[2] - goal[2]);
    out->min_touchdowns = touchdowns[0];
    for (uint32_t i = 1; i < layout.leg_count; ++i)
        if (touchdowns[i] < out->min_touchdowns) out->min_touchdowns = touchdowns[i];
    out->metrics.struct_size = sizeof out->metrics;
    if (failed(tarsus_crowd_metrics(crowd, &out->metrics), out)) goto done;
    if (failed(tarsus_crowd_pose_hash(crowd, &out->pose_hash), out)) goto done;

done:
    free(joints);
    tarsus_crowd_destroy(crowd);
    tarsus_world_destroy(world);
    tarsus_gait_destroy(gait);
    tarsus_creature_destroy(spider);
}

/* ---- Bad calls ----------------------------------------------------------------------- */

typedef struct recorder {
    capi_bad_call* out;
    size_t capacity, count;
} recorder;

static void record(recorder* r, const char* group, const char* call, tarsus_status expected,
                   tarsus_status got, const char* must_mention) {
    if (r->count < r->capacity) {
        capi_bad_call* c = &r->out[r->count];
        c->group = group, c->call = call, c->expected = expected, c->got = got;
        c->must_mention = must_mention;
        snprintf(c->message, sizeof c->message, "%s", got == TARSUS_OK ? "" : tarsus_last_error());
    }
    ++r->count;
}

size_t capi_bad_calls(const char* bad_creature_file, capi_bad_call* out, size_t capacity,
                      int* still_works) {
    recorder r = {out, capacity, 0};
    const float nan3[3] = {NAN, 0.0f, 0.0f}, ok3[3] = {0.0f, 0.0f, 0.0f};
    const float ident[4] = {0.0f, 0.0f, 0.0f, 1.0f}, nanq[4] = {0.0f, NAN, 0.0f, 1.0f};
    const uint32_t bad_tris[6] = {0, 2, 1, 1, 2, 9};
    const float nan_vertex[12] = {-10, 0, -10, 10, NAN, -10, -10, 0, 10, 10, 0, 10};
    tarsus_world* world = NULL;
    tarsus_world* w2 = NULL;
    tarsus_creature* spider = NULL;
    tarsus_creature* c2 = NULL;
    tarsus_gait* gait = NULL;
    tarsus_gait* g2 = NULL;
    tarsus_crowd* crowd = NULL;
    tarsus_crowd* cr2 = NULL;
    tarsus_creature_id id = TARSUS_NO_CREATURE, id2;
    tarsus_metrics m;
    tarsus_pose_layout layout;
    tarsus_spawn_desc at;
    uint32_t n = 0, obstacle = 0, mover = 0;
    *still_works = 0;

    /* A working setup first: the bad calls are made against it. */
    if (flatWorld(&world) != TARSUS_OK || tarsus_creature_load("spider", &spider) != TARSUS_OK ||
        tarsus_gait_load("tripod", &gait) != TARSUS_OK ||
        tarsus_crowd_create(world, NULL, &crowd) != TARSUS_OK ||
        tarsus_crowd_spawn(crowd, spider, gait, NULL, &id) != TARSUS_OK)
        goto done;

    /* NULL handles and pointers. */
    record(&r, "null handle", "crowd_step(NULL)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_crowd_step(NULL, DT_S), "crowd");
    record(&r, "null handle", "crowd_set_goal(NULL crowd)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_crowd_set_goal(NULL, id, ok3), "crowd");
    record(&r, "null handle", "crowd_set_goal(NULL goal)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_crowd_set_goal(crowd, id, NULL), "goal_ws");
    record(&r, "null handle", "crowd_spawn(NULL creature)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_crowd_spawn(crowd, NULL, gait, NULL, &id2), "creature");
    record(&r, "null handle", "crowd_spawn(NULL gait)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_crowd_spawn(crowd, spider, NULL, NULL, &id2), "gait");
    record(&r, "null handle", "crowd_create(NULL world)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_crowd_create(NULL, NULL, &cr2), "world");
    record(&r, "null handle", "crowd_metrics(NULL)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_crowd_metrics(NULL, &m), "crowd");
    record(&r, "null handle", "crowd_metrics(NULL out)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_crowd_metrics(crowd, NULL), "out");
    record(&r, "null handle", "crowd_read_pose(NULL pose)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_crowd_read_pose(crowd, id, NULL), "pose");
    record(&r, "null handle", "world_add_obstacle(NULL world)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_world_add_obstacle(NULL, NULL, &obstacle), "world");
    record(&r, "null handle", "world_create(NULL positions)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_world_create(NULL, 4, kFlatTriangles, 2, NULL, &w2), "positions");
    record(&r, "null handle", "creature_get_desc(NULL)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_creature_get_desc(NULL, NULL), "creature");
    record(&r, "null handle", "creature_load(NULL)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_creature_load(NULL, &c2), "name_or_path");
    record(&r, "null handle", "gait_create(NULL desc)", TARSUS_ERROR_NULL_ARGUMENT,
           tarsus_gait_create(NULL, &g2), "desc");
    tarsus_crowd_destroy(NULL), tarsus_world_destroy(NULL); /* allowed, no effect */
    tarsus_creature_destroy(NULL), tarsus_gait_destroy(NULL);

    /* NaN and infinity. */
    record(&r, "not finite", "crowd_set_goal(NaN)", TARSUS_ERROR_INVALID_ARGUMENT,
           tarsus_crowd_set_goal(crowd, id, nan3), "goal_ws");
    record(&r, "not finite", "crowd_step(NaN)", TARSUS_ERROR_INVALID_ARGUMENT,
           tarsus_crowd_step(crowd, NAN), "dt_s");
    record(&r, "not finite", "crowd_step(-1)", TARSUS_ERROR_INVALID_ARGUMENT,
           tarsus_crowd_step(crowd, -1.0f), "dt_s");
    record(&r, "not finite", "crowd_set_velocity(inf)", TARSUS_ERROR_INVALID_ARGUMENT,
           tarsus_crowd_set_velocity(crowd, id, ok3, INFINITY), "heading_rad");
    {
        const float path[6] = {1, 0, 0, 2, NAN, 0};
        record(&r, "not finite", "crowd_set_path(NaN point)", TARSUS_ERROR_INVALID_ARGUMENT,
               tarsus_crowd_set_path(crowd, id, path, 2), "waypoints_ws[1]");
    }
    tarsus_spawn_desc_init(&at, sizeof at);
    at.position_ws[0] = NAN;
    record(&r, "not finite", "crowd_spawn(NaN position)", TARSUS_ERROR_INVALID_ARGUMENT,
           tarsus_crowd_spawn(crowd, spider, gait, &at, &id2), "position_ws");
    record(&r, "not finite", "world_create(NaN vertex)", TARSUS_ERROR_INVALID_ARGUMENT,
           tarsus_world_create(nan_vertex, 4, kFlatTriangles, 2, NULL, &w2), "vertex 1");
    {
        tarsus_obstacle_desc o;
        tarsus_obstacle_desc_init(&o, sizeof o);
        o.motion = TARSUS_MOTION_USER;
        o.position_ws[0] = 5.0f;
        if (tarsus_world_add_obstacle(world, &o, &mover) == TARSUS_OK)
            record(&r, "not finite", "world_move_obstacle(NaN rotation)",
                   TARSUS_ERROR_INVALID_ARGUMENT,
                   tarsus_world_move_obstacle(world, mover, ok3, nanq), "rotation_ws");
        o.motion = TARSUS_MOTION_STATIC;
        o.position_ws[0] = -5.0f;
        if (tarsus_world_add_obstacle(world, &o, &obstacle) == TARSUS_OK)
            record(&r, "values", "world_move_obstacle(static obstacle)",
                   TARSUS_ERROR_INVALID_ARGUMENT,
                   tarsus_world_move_obstacle(world, obstacle, ok3, ident), "static");
        o.radius_m = NAN;
        o.shape = TARSUS_SHAPE_SPHERE;
        record(&r, "not finite", "world_add_obstacle(NaN radius)", TARSUS_ERROR_INVALID_ARGUMENT,
               tarsus_world_add_obstacle(world, &o, &obstacle), "radius_m");
        o.shape = 7;
        record(&r, "values", "world_add_obstacle(shape 7)", TARSUS_ERROR_INVALID_ARGUMENT,
               tarsus_world_add_obstacle(world, &o, &obstacle), "shape");
    }

    /* Files and text. */
    record(&r, "bad file", "creature_load(file with a bad field)", TARSUS_ERROR_BAD_FILE,
           tarsus_creature_load(bad_creature_file, &c2), "segments[0].length");
    record(&r, "bad file", "creature_load(missing file)", TARSUS_ERROR_BAD_FILE,
           tarsus_creature_load("no/such/creature.json", &c2), "no/such/creature.json");
    record(&r, "bad file", "creature_load(unknown name)", TARSUS_ERROR_NOT_FOUND,
           tarsus_creature_load("unicorn", &c2), "unicorn");
    record(&r, "bad file", "creature_parse(not JSON)", TARSUS_ERROR_BAD_FILE,
           tarsus_creature_parse("{\"legs\": [", "text.json", &c2), "text.json");
    record(&r, "bad file", "gait_parse(wrong type)", TARSUS_ERROR_BAD_FILE,
           tarsus_gait_parse("{\"pattern\": \"tripod\", \"duty_factor_slow\": \"high\"}", "g.json",
                             &g2),
           "duty_factor_slow");
    record(&r, "bad file", "world_load(missing mesh)", TARSUS_ERROR_BAD_FILE,
           tarsus_world_load("no-such-mesh.obj", TARSUS_UP_Y, 1.0f, &w2), "no-such-mesh.obj");

    /* Ids, sizes and buffers. */
    record(&r, "ids and sizes", "crowd_set_goal(unknown id)", TARSUS_ERROR_UNKNOWN_ID,
           tarsus_crowd_set_goal(crowd, 12345, ok3), "12345");
    record(&r, "ids and sizes", "world_move_obstacle(unknown id)", TARSUS_ERROR_UNKNOWN_ID,
           tarsus_world_move_obstacle(world, 99, ok3, ident), "99");
    memset(&m, 0, sizeof m); /* struct_size 0: the caller forgot it */
    record(&r, "ids and sizes", "crowd_metrics(struct_size 0)", TARSUS_ERROR_INVALID_ARGUMENT,
           tarsus_crowd_metrics(crowd, &m), "struct_size");
    layout.struct_size = sizeof layout;
    if (tarsus_crowd_pose_layout(crowd, id, &layout) == TARSUS_OK) {
        float joints[3];
        tarsus_pose pose;
        memset(&pose, 0, sizeof pose);
        pose.struct_size = sizeof pose;
        pose.joint_positions_ws = joints;
        pose.joint_capacity = 1;
        record(&r, "ids and sizes", "crowd_read_pose(1 joint of room)",
               TARSUS_ERROR_BUFFER_TOO_SMALL, tarsus_crowd_read_pose(crowd, id, &pose),
               "joint_positions_ws");
    }
    {
        tarsus_creature_id ids[1];
        record(&r, "ids and sizes", "crowd_ids(capacity 0)", TARSUS_ERROR_BUFFER_TOO_SMALL,
               tarsus_crowd_ids(crowd, ids, 0, &n), "ids");
        char dir[2];
        record(&r, "ids and sizes", "assets_dir(2 bytes)", TARSUS_ERROR_BUFFER_TOO_SMALL,
               tarsus_assets_dir(dir, sizeof dir, NULL), "buffer");
    }

    /* Values out of range. */
    record(&r, "values", "world_create(index 9 of 4)", TARSUS_ERROR_INVALID_ARGUMENT,
           tarsus_world_create(kFlat, 4, bad_tris, 2, NULL, &w2), "vertex 9");
    record(&r, "values", "world_generate(kind \"moon\")", TARSUS_ERROR_INVALID_ARGUMENT,
           tarsus_world_generate("moon", 1, 10.0f, 8, &w2), "moon");
    {
        tarsus_gait_desc g;
        tarsus_gait_desc_init(&g, sizeof g);
        g.duty_factor_slow = 1.5f;
        record(&r, "values", "gait_create(duty factor 1.5)", TARSUS_ERROR_INVALID_ARGUMENT,
               tarsus_gait_create(&g, &g2), "duty_factor_slow");
        tarsus_gait_desc_init(&g, sizeof g);
        const float offsets[2] = {0.0f, 0.5f};
        g.pattern = TARSUS_GAIT_EXPLICIT, g.phase_offsets = offsets, g.phase_offset_count = 2;
        if (tarsus_gait_create(&g, &g2) == TARSUS_OK) /* 2 offsets for 8 legs */
            record(&r, "values", "crowd_spawn(explicit gait, wrong leg count)",
                   TARSUS_ERROR_INVALID_ARGUMENT, tarsus_crowd_spawn(crowd, spider, g2, NULL, &id2),
                   "phase_offsets");
        tarsus_gait_destroy(g2), g2 = NULL;
    }
    {
        tarsus_creature_desc d;
        d.struct_size = sizeof d;
        if (tarsus_creature_get_desc(spider, &d) == TARSUS_OK) {
            tarsus_leg_desc legs[8];
            tarsus_segment_desc segments[8];
            memcpy(legs, d.legs, sizeof(tarsus_leg_desc) * (d.leg_count < 8 ? d.leg_count : 8));
            memcpy(segments, legs[0].segments, sizeof(tarsus_segment_desc) * legs[0].segment_count);
            segments[1].length_m = -2.0f;
            legs[0].segments = segments;
            d.legs = legs;
            record(&r, "values", "creature_create(segment length -2)",
                   TARSUS_ERROR_INVALID_ARGUMENT, tarsus_creature_create(&d, &c2),
                   "legs[0].segments[1].length");
            legs[0].side = 4;
            record(&r, "values", "creature_create(side 4)", TARSUS_ERROR_INVALID_ARGUMENT,
                   tarsus_creature_create(&d, &c2), "legs[0].side");
        }
    }
    {
        tarsus_crowd_desc cd;
        tarsus_crowd_desc_init(&cd, sizeof cd);
        cd.ik_iterations = 0;
        record(&r, "values", "crowd_create(ik_iterations 0)", TARSUS_ERROR_INVALID_ARGUMENT,
               tarsus_crowd_create(world, &cd, &cr2), "ik_iterations");
    }

    /* Nothing above changed the crowd: it still walks its spider. */
    {
        const float goal[3] = {1.0f, 0.0f, 0.0f};
        int ok = tarsus_crowd_count(crowd, &n) == TARSUS_OK && n == 1 &&
                 tarsus_crowd_set_goal(crowd, id, goal) == TARSUS_OK;
        for (int f = 0; ok && f < 120; ++f) ok = tarsus_crowd_step(crowd, DT_S) == TARSUS_OK;
        m.struct_size = sizeof m;
        ok = ok && tarsus_crowd_metrics(crowd, &m) == TARSUS_OK && m.nan_count == 0 &&
             m.steps_taken > 0;
        *still_works = ok && c2 == NULL && g2 == NULL && w2 == NULL && cr2 == NULL;
    }

done:
    tarsus_creature_destroy(c2);
    tarsus_world_destroy(w2);
    tarsus_crowd_destroy(cr2);
    tarsus_crowd_destroy(crowd);
    tarsus_world_destroy(world);
    tarsus_gait_destroy(gait);
    tarsus_creature_destroy(spider);
    return r.count;
}

/* ---- struct_size, lifetimes, version ----------------------------------------------- */

#define FAIL(...)                                 \
    do {                                          \
        snprintf(failure, capacity, __VA_ARGS__); \
        goto done;                                \
    } while (0)

int capi_struct_sizes(char* failure, size_t capacity) {
    tarsus_world* world = NULL;
    tarsus_crowd* crowd = NULL;
    int ok = 0;
    /* A caller built against a newer header, whose structs have two more fields. */
    struct {
        tarsus_metrics m;
        uint64_t future[2];
    } newer;
    struct {
        tarsus_crowd_desc d;
        uint64_t future[2];
    } newer_desc;
    tarsus_metrics shorter;
    if (flatWorld(&world) != TARSUS_OK) FAIL("world_create: %s", tarsus_last_error());
    if (tarsus_crowd_desc_init(&newer_desc.d, sizeof newer_desc) != TARSUS_OK)
        FAIL("crowd_desc_init(newer): %s", tarsus_last_error());
    if (newer_desc.future[0] != 0 || newer_desc.future[1] != 0 || newer_desc.d.seed != 1)
        FAIL("crowd_desc_init(newer): the tail is not zeroed or the defaults are missing");
    newer_desc.future[0] = 0xDEADBEEF; /* a field this library does not know: ignored */
    if (tarsus_crowd_create(world, &newer_desc.d, &crowd) != TARSUS_OK)
        FAIL("crowd_create(newer desc): %s", tarsus_last_error());
    memset(&newer, 0xFF, sizeof newer);
    newer.m.struct_size = sizeof newer;
    if (tarsus_crowd_metrics(crowd, &newer.m) != TARSUS_OK)
        FAIL("crowd_metrics(newer): %s", tarsus_last_error());
    if (newer.future[0] != 0 || newer.future[1] != 0)
        FAIL("crowd_metrics(newer): the unknown tail was not zeroed");
    if (newer.m.struct_size != sizeof(tarsus_metrics))
        FAIL("crowd_metrics(newer): struct_size %zu, expected the %zu bytes filled",
             newer.m.struct_size, sizeof(tarsus_metrics));
    if (newer.m.steps_taken != 0 || newer.m.nan_count != 0)
        FAIL("crowd_metrics(newer): fields not filled");
    /* The first version's struct ended at nan_count: such a caller gets just those fields. */
    shorter.struct_size = offsetof(tarsus_metrics, nan_count) + sizeof shorter.nan_count;
    shorter.joint_limit_deg_max = -1.0;
    if (tarsus_crowd_metrics(crowd, &shorter) != TARSUS_OK)
        FAIL("crowd_metrics(first version's size): %s", tarsus_last_error());
    if (shorter.joint_limit_deg_max != -1.0)
        FAIL("crowd_metrics(first version's size): wrote past its struct_size");
    shorter.struct_size = offsetof(tarsus_metrics, nan_count); /* older than any version */
    if (tarsus_crowd_metrics(crowd, &shorter) != TARSUS_ERROR_INVALID_ARGUMENT)
        FAIL("crowd_metrics(too short): accepted");
    ok = 1;
done:
    tarsus_crowd_destroy(crowd);
    tarsus_world_destroy(world);
    return ok;
}

int capi_world_released_first(char* failure, size_t capacity) {
    tarsus_world* world = NULL;
    tarsus_creature* spider = NULL;
    tarsus_gait* gait = NULL;
    tarsus_crowd* crowd = NULL;
    tarsus_creature_id id;
    tarsus_metrics m;
    const float goal[3] = {1.0f, 0.0f, 0.0f};
    int ok = 0;
    if (flatWorld(&world) != TARSUS_OK || tarsus_creature_load("spider", &spider) != TARSUS_OK ||
        tarsus_gait_load("tripod", &gait) != TARSUS_OK ||
        tarsus_crowd_create(world, NULL, &crowd) != TARSUS_OK)
        FAIL("setup: %s", tarsus_last_error());
    tarsus_world_destroy(world), world = NULL;      /* the crowd keeps the world */
    tarsus_creature_destroy(spider), spider = NULL; /* spawn copies, so load again */
    if (tarsus_creature_load("spider", &spider) != TARSUS_OK ||
        tarsus_crowd_spawn(crowd, spider, gait, NULL, &id) != TARSUS_OK)
        FAIL("spawn after the world's handle went: %s", tarsus_last_error());
    tarsus_creature_destroy(spider), spider = NULL;
    tarsus_gait_destroy(gait), gait = NULL;
    if (tarsus_crowd_set_goal(crowd, id, goal) != TARSUS_OK)
        FAIL("set_goal: %s", tarsus_last_error());
    for (int f = 0; f < 60; ++f)
        if (tarsus_crowd_step(crowd, DT_S) != TARSUS_OK) FAIL("step: %s", tarsus_last_error());
    m.struct_size = sizeof m;
    if (tarsus_crowd_metrics(crowd, &m) != TARSUS_OK || m.nan_count != 0)
        FAIL("metrics: %s", tarsus_last_error());
    ok = 1;
done:
    tarsus_crowd_destroy(crowd);
    tarsus_world_destroy(world);
    tarsus_gait_destroy(gait);
    tarsus_creature_destroy(spider);
    return ok;
}

int capi_obstacles(char* failure, size_t capacity) {
    tarsus_world* world = NULL;
    tarsus_obstacle_desc box, ball;
    tarsus_ray_hit hit;
    const float down[3] = {0.0f, -1.0f, 0.0f}, above_box[3] = {2.0f, 5.0f, 0.0f};
    const float above_path[3] = {2.0f, 5.0f, 5.0f}, elsewhere[3] = {-2.0f, 0.5f, 0.0f};
    const float identity[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    const float path[6] = {0.0f, 0.4f, 5.0f, 4.0f, 0.4f, 5.0f};
    uint32_t box_id = 0, ball_id = 0;
    int ok = 0;
    hit.struct_size = sizeof hit;
    if (flatWorld(&world) != TARSUS_OK) FAIL("world: %s", tarsus_last_error());
    tarsus_obstacle_desc_init(&box, sizeof box);
    box.motion = TARSUS_MOTION_USER, box.tag = TARSUS_TAG_FORBIDDEN;
    box.position_ws[0] = 2.0f, box.position_ws[1] = 0.5f;
    if (tarsus_world_add_obstacle(world, &box, &box_id) != TARSUS_OK)
        FAIL("box: %s", tarsus_last_error());
    if (tarsus_world_raycast(world, above_box, down, 100.0f, &hit) != TARSUS_OK || !hit.hit ||
        hit.geometry_id != box_id || hit.tag != TARSUS_TAG_FORBIDDEN ||
        fabsf(hit.point_ws[1] - 1.0f) > 1e-4f)
        FAIL("the ray misses the box's top at y = 1 (hit %d, id %u, y %g)", hit.hit,
             hit.geometry_id, (double)hit.point_ws[1]);
    if (tarsus_world_move_obstacle(world, box_id, elsewhere, identity) != TARSUS_OK)
        FAIL("move: %s", tarsus_last_error());
    if (tarsus_world_raycast(world, above_box, down, 100.0f, &hit) != TARSUS_OK ||
        hit.geometry_id != 0)
        FAIL("the moved box is still hit where it was");
    tarsus_obstacle_desc_init(&ball, sizeof ball);
    ball.shape = TARSUS_SHAPE_SPHERE, ball.radius_m = 0.4f, ball.motion = TARSUS_MOTION_PATH;
    ball.path_ws = path, ball.path_point_count = 2, ball.speed_m_s = 1.0f, ball.loop = 0;
    if (tarsus_world_add_obstacle(world, &ball, &ball_id) != TARSUS_OK ||
        tarsus_world_update(world, 2.0) != TARSUS_OK) /* 2 m along its path: at x = 2 */
        FAIL("ball: %s", tarsus_last_error());
    if (tarsus_world_raycast(world, above_path, down, 100.0f, &hit) != TARSUS_OK ||
        hit.geometry_id != ball_id)
        FAIL("the scripted ball is not under x = 2 at t = 2 s (id %u)", hit.geometry_id);
    ok = 1;
done:
    tarsus_world_destroy(world);
    return ok;
}

int capi_version_matches(void) { return strcmp(tarsus_version(), TARSUS_VERSION_STRING) == 0; }
