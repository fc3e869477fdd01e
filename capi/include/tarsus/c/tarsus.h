#pragma once
/* tarsus's C API: procedural locomotion of many-legged creatures for game engines and
 * other hosts that need a stable C ABI (Unity native plugins, Godot GDExtension, Unreal
 * modules, Python's ctypes). Shared library libtarsus_c.so, CMake target tarsus::c,
 * pkg-config module tarsus-c.
 *
 * Conventions, the same for every function:
 *  - Handles are opaque pointers (tarsus_world, tarsus_creature, tarsus_gait,
 *    tarsus_crowd), created by tarsus_X_create / _load / _parse and released by
 *    tarsus_X_destroy (NULL is accepted and ignored). A crowd keeps its world alive:
 *    the world may be destroyed first, its memory goes with the last crowd.
 *  - Functions that can fail return a tarsus_status: TARSUS_OK (0) or an error code.
 *    On an error, nothing was changed (an out handle or id is set to NULL or
 *    TARSUS_NO_CREATURE) and tarsus_last_error() holds a one-line message
 *    naming the function and the field ("tarsus_crowd_set_goal: goal_ws: must be finite,
 *    got (nan, 0, 0)"; a file error names the file and its JSON path). No C++ exception
 *    ever crosses this boundary; a NULL handle or pointer is an error, not a crash.
 *  - Structs that may grow carry a `struct_size` the caller sets to sizeof(the struct)
 *    (tarsus_X_init does it for input structs and fills the defaults). The library
 *    reads and writes only those bytes, so a program compiled against an older header
 *    keeps working with a newer library: fields appended later take their defaults
 *    (inputs) or are not written (outputs). Fields are only ever appended.
 *  - Vectors are float[3] (x, y, z) and quaternions float[4] (x, y, z, w), in world
 *    space (suffix _ws: y up, unit meter) or a creature's body space (_bs: x right,
 *    y up, z forward). Angles are radians, times seconds.
 *  - A world and the crowds on it are used from one thread at a time; tarsus_crowd_step
 *    itself runs the creatures in parallel (oneTBB). Different worlds are independent.
 *
 * Usage (error checks left out):
 *   tarsus_world* world;  tarsus_world_create(positions, nv, indices, nt, NULL, &world);
 *   tarsus_creature* spider;  tarsus_creature_load("spider", &spider);
 *   tarsus_gait* tripod;  tarsus_gait_load("tripod", &tripod);
 *   tarsus_crowd* crowd;  tarsus_crowd_create(world, NULL, &crowd);
 *   tarsus_spawn_desc at;  tarsus_spawn_desc_init(&at, sizeof at);
 *   tarsus_creature_id id;  tarsus_crowd_spawn(crowd, spider, tripod, &at, &id);
 *   const float goal[3] = {10, 0, 0};  tarsus_crowd_set_goal(crowd, id, goal);
 *   for (int i = 0; i < 600; ++i) tarsus_crowd_step(crowd, 1.0f / 60.0f);
 *   tarsus_pose_layout layout = {sizeof layout};  tarsus_crowd_pose_layout(crowd, id, &layout);
 *   (allocate 3 * layout.joint_count floats, point a tarsus_pose at them, then)
 *   tarsus_crowd_read_pose(crowd, id, &pose);
 */

#include <stddef.h>
#include <stdint.h>

#include "tarsus/version.h"

/* The functions libtarsus_c.so exports (it is built with hidden visibility otherwise). */
#if defined(__GNUC__)
#define TARSUS_C_API __attribute__((visibility("default")))
#else
#define TARSUS_C_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Status, errors, version ------------------------------------------------------ */

typedef int32_t tarsus_status;
enum {
    TARSUS_OK = 0,
    TARSUS_ERROR_NULL_ARGUMENT = 1,    /* a handle or a required pointer is NULL */
    TARSUS_ERROR_INVALID_ARGUMENT = 2, /* a value out of range or not finite, a bad struct_size */
    TARSUS_ERROR_BAD_FILE = 3,         /* a file could not be read or saved, or has a bad field */
    TARSUS_ERROR_NOT_FOUND = 4,        /* an unknown creature or gait name, no assets folder */
    TARSUS_ERROR_UNKNOWN_ID = 5,       /* no creature or obstacle with this id */
    TARSUS_ERROR_BUFFER_TOO_SMALL = 6, /* a caller-owned array has too few elements */
    TARSUS_ERROR_OUT_OF_MEMORY = 7,
    TARSUS_ERROR_INTERNAL = 8 /* a defect in tarsus: the message says what */
};

/* "TARSUS_OK", "TARSUS_ERROR_BAD_FILE", ...; "TARSUS_ERROR_UNKNOWN_STATUS" otherwise. */
TARSUS_C_API const char* tarsus_status_name(tarsus_status status);
/* The message of the last call that failed on this thread ("" if none failed yet).
   Valid until the next failing call on this thread. */
TARSUS_C_API const char* tarsus_last_error(void);
/* The library's version, "MAJOR.MINOR.PATCH" (TARSUS_VERSION_STRING of the header it
   was built with; compare them to catch a header and library of different versions). */
TARSUS_C_API const char* tarsus_version(void);

/* The assets folder (creatures/, gaits/, scenes/, terrains/), found as
   tarsus/scene/assets.h describes: $TARSUS_ASSETS, beside the program or library, the
   install prefix. Writes it with a final NUL into buffer when capacity is enough;
   *length (if not NULL) gets its length without the NUL either way. A NULL buffer or
   too small a capacity gives TARSUS_ERROR_BUFFER_TOO_SMALL. */
TARSUS_C_API tarsus_status tarsus_assets_dir(char* buffer, size_t capacity, size_t* length);

/* ---- World: terrain and obstacles --------------------------------------------------- */

typedef struct tarsus_world tarsus_world;

/* What feet may do on a surface. */
enum { TARSUS_TAG_WALKABLE = 0, TARSUS_TAG_FORBIDDEN = 1 };
/* Up axis of a mesh file; a z-up file is turned so that its +z is world +y. */
enum { TARSUS_UP_Y = 0, TARSUS_UP_Z = 1 };

/* A world whose terrain is these triangles (copied). positions: 3 floats per vertex,
   unit meter, world space (y up), finite; indices: 3 per triangle, each < vertex_count,
   counter-clockwise seen from the walkable side; tags: one TARSUS_TAG_* per triangle,
   or NULL for all walkable. */
TARSUS_C_API tarsus_status tarsus_world_create(const float* positions, uint32_t vertex_count,
                                               const uint32_t* indices, uint32_t triangle_count,
                                               const uint8_t* tags, tarsus_world** out);
/* A world whose terrain is a mesh file (.obj .off .ply .stl), with up_axis TARSUS_UP_*
   and every coordinate multiplied by scale (finite, > 0). */
TARSUS_C_API tarsus_status tarsus_world_load(const char* path, int32_t up_axis, float scale,
                                             tarsus_world** out);
/* A world on a procedural terrain: kind "flat", "hills", "ramp", "stairs", "boulders",
   "gaps" or "playground", a seed, the side of the square in meters (0, 1e5] and the grid
   cells per side [1, 4096], with that kind's default parameters. */
TARSUS_C_API tarsus_status tarsus_world_generate(const char* kind, uint64_t seed, float size_m,
                                                 int32_t cells, tarsus_world** out);
/* Releases the caller's reference; crowds on the world keep it until they go. */
TARSUS_C_API void tarsus_world_destroy(tarsus_world* world);

enum {
    TARSUS_SHAPE_BOX = 0,     /* half_extents_m around the obstacle's origin */
    TARSUS_SHAPE_SPHERE = 1,  /* radius_m around its origin */
    TARSUS_SHAPE_CAPSULE = 2, /* radius_m around the local segment (0, +-half_height_m, 0) */
    TARSUS_SHAPE_MESH = 3     /* mesh_* triangles in local coordinates */
};
enum {
    TARSUS_MOTION_STATIC = 0,         /* never moves */
    TARSUS_MOTION_BACK_AND_FORTH = 1, /* offset amplitude_ws * sin(2 pi t / period_s) */
    TARSUS_MOTION_ROTATION = 2,       /* spins about axis_ws at angular_speed_rad_s */
    TARSUS_MOTION_PATH = 3,           /* its origin follows path_ws at speed_m_s */
    TARSUS_MOTION_USER = 4            /* moved only by tarsus_world_move_obstacle */
};

typedef struct tarsus_obstacle_desc {
    size_t struct_size;      /* sizeof(tarsus_obstacle_desc); set by tarsus_obstacle_desc_init */
    int32_t shape;           /* TARSUS_SHAPE_*. default box */
    int32_t tag;             /* TARSUS_TAG_* for the whole obstacle. default walkable */
    int32_t motion;          /* TARSUS_MOTION_*. default static */
    float half_extents_m[3]; /* box half sizes, each > 0. unit: meter. default 0.5 */
    float radius_m;          /* sphere and capsule radius, > 0. unit: meter. default 0.5 */
    float half_height_m;     /* capsule half axis length, >= 0. unit: meter. default 0.5 */
    const float* mesh_positions;  /* mesh: 3 floats per vertex, local. unit: meter */
    uint32_t mesh_vertex_count;   /* mesh: number of vertices */
    const uint32_t* mesh_indices; /* mesh: 3 per triangle */
    uint32_t mesh_triangle_count; /* mesh: number of triangles, >= 1 */
    float position_ws[3];         /* origin at t = 0. unit: meter. default 0 */
    float rotation_ws[4];      /* orientation at t = 0, unit quaternion x y z w. default identity */
    float amplitude_ws[3];     /* back and forth: largest offset. unit: meter. default 0 */
    float period_s;            /* back and forth: period, > 0. unit: second. default 4 */
    float axis_ws[3];          /* rotation: axis, non-zero. default +y */
    float angular_speed_rad_s; /* rotation: speed. unit: radian/second. default 0.5 */
    const float* path_ws;      /* path: 3 floats per point, >= 2 points. unit: meter */
    uint32_t path_point_count; /* path: number of points */
    float speed_m_s;           /* path: speed, >= 0. unit: meter/second. default 1 */
    int32_t loop;              /* path: 1 closed loop, 0 back and forth. default 1 */
} tarsus_obstacle_desc;

/* Fills the defaults above into the first struct_size bytes (pass sizeof *desc). */
TARSUS_C_API tarsus_status tarsus_obstacle_desc_init(tarsus_obstacle_desc* desc,
                                                     size_t struct_size);
/* Adds an obstacle (arrays copied); *out_id gets its id (1, 2, ... in the order added). */
TARSUS_C_API tarsus_status tarsus_world_add_obstacle(tarsus_world* world,
                                                     const tarsus_obstacle_desc* desc,
                                                     uint32_t* out_id);
/* Moves a moving obstacle (any motion but TARSUS_MOTION_STATIC, which is baked) to a
   new pose: position (meter) and unit quaternion (x y z w), both finite. */
TARSUS_C_API tarsus_status tarsus_world_move_obstacle(tarsus_world* world, uint32_t id,
                                                      const float position_ws[3],
                                                      const float rotation_ws[4]);
/* Evaluates every scripted motion at time t_s (finite, seconds since the start). */
TARSUS_C_API tarsus_status tarsus_world_update(tarsus_world* world, double t_s);

typedef struct tarsus_ray_hit {
    size_t struct_size;   /* sizeof(tarsus_ray_hit), set by the caller */
    int32_t hit;          /* 1 when the ray hit something within max_distance_m */
    int32_t tag;          /* TARSUS_TAG_* of the surface hit */
    uint32_t geometry_id; /* 0 the terrain, else the obstacle's id */
    float distance_m;     /* along the ray. unit: meter */
    float point_ws[3];    /* unit: meter */
    float normal_ws[3];   /* unit geometric normal, facing the ray's origin */
} tarsus_ray_hit;

/* The first surface along a ray (direction non-zero; normalized here). */
TARSUS_C_API tarsus_status tarsus_world_raycast(tarsus_world* world, const float origin_ws[3],
                                                const float direction_ws[3], float max_distance_m,
                                                tarsus_ray_hit* out);

/* ---- Creatures ------------------------------------------------------------------------ */

typedef struct tarsus_creature tarsus_creature; /* an immutable, validated description */

enum { TARSUS_JOINT_FREE = 0, TARSUS_JOINT_HINGE = 1, TARSUS_JOINT_CONE = 2 };
enum { TARSUS_SIDE_LEFT = -1, TARSUS_SIDE_CENTER = 0, TARSUS_SIDE_RIGHT = 1 };

/* These four element structs are fixed (they sit in arrays): they never grow. */
typedef struct tarsus_joint_desc {
    int32_t kind;        /* TARSUS_JOINT_*. default hinge */
    float axis_lf[3];    /* hinge axis in the leg frame (x out, y up). default (0, 0, 1) */
    float min_rad;       /* hinge range about the rest pose, within [-pi, pi]. default -pi/2 */
    float max_rad;       /* >= min_rad. default pi/2 */
    float cone_x_rad;    /* cone half angle across the leg, (0, pi]. default pi/3 */
    float cone_y_rad;    /* cone half angle along the pitch, (0, pi]. default pi/3 */
    float twist_min_rad; /* twist range about the segment. default -pi/6 */
    float twist_max_rad; /* default pi/6 */
} tarsus_joint_desc;

typedef struct tarsus_segment_desc {
    float length_m;          /* bone length, > 0. unit: meter. default 0.1 */
    float radius_m;          /* drawing and clearance radius, > 0. unit: meter. default 0.01 */
    tarsus_joint_desc joint; /* the joint at the segment's hip end */
} tarsus_segment_desc;

typedef struct tarsus_leg_desc {
    const char* name;      /* unique in the creature, e.g. "R1" */
    int32_t side;          /* TARSUS_SIDE_*. default right */
    uint32_t body_segment; /* body segment the hip hangs on (0 = front). default 0 */
    float hip_bs[3];       /* hip in body space. unit: meter. default (0.1, 0, 0) */
    float rest_foot_bs[3]; /* foot at rest, standing. unit: meter. default (0.3, -0.1, 0) */
    float bend_hint_bs[3]; /* where the knees bend toward. default (0, 1, 0) */
    float foot_radius_m;   /* no other foot lands within it. unit: meter. default 0.02 */
    const tarsus_segment_desc* segments; /* 2 to 6, hip to foot */
    uint32_t segment_count;
} tarsus_leg_desc;

typedef struct tarsus_body_part_desc {
    float center_bs[3];    /* ellipsoid centre. unit: meter. default 0 */
    float radii_m[3];      /* half extents, each > 0. unit: meter. default (0.1, 0.05, 0.15) */
    uint32_t body_segment; /* segment it belongs to. default 0 */
} tarsus_body_part_desc;

typedef struct tarsus_creature_desc {
    size_t struct_size; /* sizeof(tarsus_creature_desc); set by tarsus_creature_desc_init */
    const char* name;   /* e.g. "spider". default "creature" */
    const tarsus_body_part_desc* body_parts; /* >= 1 ellipsoids */
    uint32_t body_part_count;
    uint32_t body_segment_count; /* 1 for a rigid body; a centipede has many. default 1 */
    float segment_spacing_m;     /* arc length between segments, > 0 if several. default 0 */
    float standing_height_m;     /* pelvis height over flat ground at rest. default 0.1 */
    uint32_t color_rgba;         /* drawing colour 0xAABBGGRR. default 0xFF3A3A3A */
    const tarsus_leg_desc* legs; /* >= 1, mirrored pairs written out */
    uint32_t leg_count;
    float max_speed_mps;             /* > 0. unit: m/s. default 0.5 */
    float max_accel_mps2;            /* > 0. unit: m/s^2. default 1 */
    float max_turn_rate_radps;       /* > 0. unit: rad/s. default 1.5 */
    float max_slope_rad;             /* steepest ground a foot lands on, (0, pi/2]. default 0.6 */
    float preferred_direction_bs[3]; /* "forward" when driven; (1, 0, 0) for a crab */
    const char* default_gait;        /* gait name used when none is given. default "tripod" */
} tarsus_creature_desc;

TARSUS_C_API tarsus_status tarsus_creature_desc_init(tarsus_creature_desc* desc,
                                                     size_t struct_size);
TARSUS_C_API void tarsus_leg_desc_init(tarsus_leg_desc* leg);
TARSUS_C_API void tarsus_segment_desc_init(tarsus_segment_desc* segment);
TARSUS_C_API void tarsus_body_part_desc_init(tarsus_body_part_desc* part);

/* A creature from a description (everything copied). Errors name the field:
   "legs[3].segments[1].length_m: must be > 0, got -2". */
TARSUS_C_API tarsus_status tarsus_creature_create(const tarsus_creature_desc* desc,
                                                  tarsus_creature** out);
/* A creature file (docs/file-formats.md): a path (holding '/' or ending in .json), or a
   shipped name ("spider": assets/creatures/spider.json in the assets folder). */
TARSUS_C_API tarsus_status tarsus_creature_load(const char* name_or_path, tarsus_creature** out);
/* A creature from JSON text; label names it in messages. */
TARSUS_C_API tarsus_status tarsus_creature_parse(const char* json, const char* label,
                                                 tarsus_creature** out);
/* The description; its pointers stay valid while the creature lives. */
TARSUS_C_API tarsus_status tarsus_creature_get_desc(const tarsus_creature* creature,
                                                    tarsus_creature_desc* out);
/* The creature's mean leg span (horizontal hip to rest foot), the unit of gait lengths
   and of the distances the tests walk. unit: meter */
TARSUS_C_API tarsus_status tarsus_creature_leg_span(const tarsus_creature* creature,
                                                    float* out_span_m);
/* Saves it as a creature file, atomically (a failed save leaves the old file). */
TARSUS_C_API tarsus_status tarsus_creature_save(const tarsus_creature* creature, const char* path);
TARSUS_C_API void tarsus_creature_destroy(tarsus_creature* creature);

/* ---- Gaits ------------------------------------------------------------------------------ */

typedef struct tarsus_gait tarsus_gait; /* an immutable, validated description */

enum {
    TARSUS_GAIT_TRIPOD = 0,
    TARSUS_GAIT_TETRAPOD = 1,
    TARSUS_GAIT_RIPPLE = 2,
    TARSUS_GAIT_WAVE = 3,
    TARSUS_GAIT_METACHRONAL = 4,
    TARSUS_GAIT_EXPLICIT = 5 /* phase_offsets given per leg */
};

typedef struct tarsus_gait_desc {
    size_t struct_size;         /* sizeof(tarsus_gait_desc); set by tarsus_gait_desc_init */
    const char* name;           /* default "tripod" */
    int32_t pattern;            /* TARSUS_GAIT_*. default tripod */
    const float* phase_offsets; /* explicit only: one per leg, in [0, 1) */
    uint32_t phase_offset_count;
    float duty_factor_slow;   /* planted fraction of the cycle at rest, (0, 1). default 0.65 */
    float duty_factor_fast;   /* at top speed, (0, slow]. default 0.5 */
    float stride_scale;       /* stride / leg span, (0, 4]. default 0.8 */
    float step_height_scale;  /* swing height / leg span, [0, 2]. default 0.25 */
    float tempo_min_hz;       /* cycle frequency range, 0 < min <= max. unit: Hz. default 0.5 */
    float tempo_max_hz;       /* default 4 */
    float feet_spacing_scale; /* rest stance scale, (0, 2]. default 1 */
    float stand_speed_mps;    /* below it the creature stands, >= 0. unit: m/s. default 0.01 */
} tarsus_gait_desc;

TARSUS_C_API tarsus_status tarsus_gait_desc_init(tarsus_gait_desc* desc, size_t struct_size);
/* Errors name the field: "duty_factor_slow: must be in (0, 1), got 1.5". */
TARSUS_C_API tarsus_status tarsus_gait_create(const tarsus_gait_desc* desc, tarsus_gait** out);
/* A gait file: a path, or a shipped name ("tripod": assets/gaits/tripod.json). */
TARSUS_C_API tarsus_status tarsus_gait_load(const char* name_or_path, tarsus_gait** out);
TARSUS_C_API tarsus_status tarsus_gait_parse(const char* json, const char* label,
                                             tarsus_gait** out);
/* The description; its pointers stay valid while the gait lives. */
TARSUS_C_API tarsus_status tarsus_gait_get_desc(const tarsus_gait* gait, tarsus_gait_desc* out);
TARSUS_C_API tarsus_status tarsus_gait_save(const tarsus_gait* gait, const char* path);
TARSUS_C_API void tarsus_gait_destroy(tarsus_gait* gait);

/* ---- Crowd ------------------------------------------------------------------------------- */

typedef struct tarsus_crowd tarsus_crowd;
/* A creature's id in its crowd; never reused within one crowd. */
typedef uint32_t tarsus_creature_id;
#define TARSUS_NO_CREATURE 0xFFFFFFFFu

enum { TARSUS_IK_FABRIK = 0, TARSUS_IK_FABRIK_UNCONSTRAINED = 1, TARSUS_IK_TWO_BONE = 2 };
enum {
    TARSUS_LOD_FULL = 0,
    TARSUS_LOD_REDUCED = 1,
    TARSUS_LOD_COARSE = 2,
    TARSUS_LOD_OFFSCREEN = 3
};

typedef struct tarsus_crowd_desc {
    size_t struct_size;       /* sizeof(tarsus_crowd_desc); set by tarsus_crowd_desc_init */
    uint64_t seed;            /* seeds every creature's random choices. default 1 */
    int32_t ik_iterations;    /* FABRIK iterations at full detail, [1, 1000]. default 10 */
    int32_t ik_solver;        /* TARSUS_IK_*. default constrained FABRIK */
    int32_t trajectory_tests; /* 1: test swing trajectories for clearance. default 1 */
    int32_t quality_metrics;  /* 1: measure slide, penetration, IK error. default 1 */
    float separation_gain;    /* steering between creatures, >= 0 (0 off). default 1 */
    int32_t block_size;       /* creatures per parallel block, >= 1 (never changes results). 64 */
    int32_t lod_enabled;      /* 1: level of detail by camera distance. default 0 */
    float lod_full_m;         /* full detail up to this distance. unit: meter. default 15 */
    float lod_reduced_m;      /* reduced up to this, >= full. default 40 */
    float lod_coarse_m;       /* coarse up to this, >= reduced; beyond, off-screen. default 100 */
    float lod_hysteresis_m;   /* >= 0. default 2 */
} tarsus_crowd_desc;

TARSUS_C_API tarsus_status tarsus_crowd_desc_init(tarsus_crowd_desc* desc, size_t struct_size);
/* A crowd on a world (which it keeps alive); desc NULL takes the defaults. */
TARSUS_C_API tarsus_status tarsus_crowd_create(tarsus_world* world, const tarsus_crowd_desc* desc,
                                               tarsus_crowd** out);
TARSUS_C_API void tarsus_crowd_destroy(tarsus_crowd* crowd);

typedef struct tarsus_spawn_desc {
    size_t struct_size;   /* sizeof(tarsus_spawn_desc); set by tarsus_spawn_desc_init */
    float position_ws[3]; /* a point on or near the ground under the body. default 0 */
    float heading_rad;    /* about up_ws; 0 faces +z, pi/2 faces +x. default 0 */
    float up_ws[3];       /* the creature's own up, non-zero. default (0, 1, 0) */
} tarsus_spawn_desc;

TARSUS_C_API tarsus_status tarsus_spawn_desc_init(tarsus_spawn_desc* desc, size_t struct_size);
/* Places a creature standing in its rest stance on the ground under `at` (NULL: the
   defaults). The creature and gait are copied: they may be destroyed afterwards. */
TARSUS_C_API tarsus_status tarsus_crowd_spawn(tarsus_crowd* crowd, const tarsus_creature* creature,
                                              const tarsus_gait* gait, const tarsus_spawn_desc* at,
                                              tarsus_creature_id* out_id);
TARSUS_C_API tarsus_status tarsus_crowd_remove(tarsus_crowd* crowd, tarsus_creature_id id);
/* Walk to a point (finite) and stop there. */
TARSUS_C_API tarsus_status tarsus_crowd_set_goal(tarsus_crowd* crowd, tarsus_creature_id id,
                                                 const float goal_ws[3]);
/* Walk along waypoints (3 floats each, finite, copied), stopping at the last; 0 stops. */
TARSUS_C_API tarsus_status tarsus_crowd_set_path(tarsus_crowd* crowd, tarsus_creature_id id,
                                                 const float* waypoints_ws, uint32_t count);
/* Drive by velocity (m/s, projected on the ground, clamped to the creature's top speed)
   facing heading_rad (as tarsus_spawn_desc). */
TARSUS_C_API tarsus_status tarsus_crowd_set_velocity(tarsus_crowd* crowd, tarsus_creature_id id,
                                                     const float velocity_ws[3], float heading_rad);
/* Stand still, settling into the rest stance. */
TARSUS_C_API tarsus_status tarsus_crowd_stop(tarsus_crowd* crowd, tarsus_creature_id id);
/* Live gait change, blended over one cycle. */
TARSUS_C_API tarsus_status tarsus_crowd_set_gait(tarsus_crowd* crowd, tarsus_creature_id id,
                                                 const tarsus_gait* gait);
/* Camera position for the level of detail. */
TARSUS_C_API tarsus_status tarsus_crowd_set_camera(tarsus_crowd* crowd, const float camera_ws[3]);
/* One frame for every creature: dt_s finite and > 0 (clamped to 0.1). Commits the
   world's obstacle moves first. */
TARSUS_C_API tarsus_status tarsus_crowd_step(tarsus_crowd* crowd, float dt_s);

TARSUS_C_API tarsus_status tarsus_crowd_count(const tarsus_crowd* crowd, uint32_t* out_count);
/* Ids in the crowd's internal order (the order of tarsus_crowd_read_bodies). *count gets
   the number of creatures; ids may be NULL to ask only that. */
TARSUS_C_API tarsus_status tarsus_crowd_ids(const tarsus_crowd* crowd, tarsus_creature_id* ids,
                                            uint32_t capacity, uint32_t* count);
/* Every creature's front body segment, in the order of tarsus_crowd_ids: positions
   (3 floats each) and rotations (4 each, x y z w); either may be NULL. */
TARSUS_C_API tarsus_status tarsus_crowd_read_bodies(const tarsus_crowd* crowd, float* positions_ws,
                                                    float* rotations_ws, uint32_t capacity,
                                                    uint32_t* count);

typedef struct tarsus_creature_state {
    size_t struct_size;   /* sizeof(tarsus_creature_state), set by the caller */
    float position_ws[3]; /* pelvis (front body segment). unit: meter */
    float heading_rad;    /* as tarsus_spawn_desc */
    float velocity_ws[3]; /* body velocity. unit: m/s */
    float duty_factor;    /* current duty factor, (0, 1) */
    float tempo_hz;       /* current cycle frequency. unit: Hz */
    int32_t lod;          /* TARSUS_LOD_* used in the last step */
    uint64_t steps_taken; /* completed swings of this creature */
} tarsus_creature_state;

TARSUS_C_API tarsus_status tarsus_crowd_creature_state(const tarsus_crowd* crowd,
                                                       tarsus_creature_id id,
                                                       tarsus_creature_state* out);

/* How big a creature's pose is, to size the arrays of tarsus_pose. */
typedef struct tarsus_pose_layout {
    size_t struct_size;          /* sizeof(tarsus_pose_layout), set by the caller */
    uint32_t body_segment_count; /* body transforms */
    uint32_t leg_count;          /* legs */
    uint32_t joint_count;        /* joints of all legs: each leg has segments + 1 */
    uint32_t bone_count;         /* bones (segments) of all legs */
} tarsus_pose_layout;

TARSUS_C_API tarsus_status tarsus_crowd_pose_layout(const tarsus_crowd* crowd,
                                                    tarsus_creature_id id, tarsus_pose_layout* out);

/* Caller-owned arrays a pose is written into; any pointer may be NULL (skipped). Legs
   come in the creature's order, each leg's joints hip first, foot last. */
typedef struct tarsus_pose {
    size_t struct_size;           /* sizeof(tarsus_pose), set by the caller */
    float* body_positions_ws;     /* 3 per body segment, front first. unit: meter */
    float* body_rotations_ws;     /* 4 per body segment: body -> world, x y z w */
    uint32_t body_capacity;       /* body segments the two arrays above hold */
    float* joint_positions_ws;    /* 3 per joint. unit: meter */
    uint32_t joint_capacity;      /* joints it holds */
    float* bone_rotations_ws;     /* 4 per bone: bone frame -> world (+y along the bone) */
    float* bone_rotations_ls;     /* 4 per bone: relative to its parent (bone 0: the leg root) */
    uint32_t bone_capacity;       /* bones the two arrays above hold */
    uint32_t* leg_joint_counts;   /* 1 per leg: joints of that leg */
    float* leg_root_rotations_ws; /* 4 per leg: the leg frame at the hip */
    float* leg_targets_ws;        /* 3 per leg: IK target (planted foot or swing sample) */
    float* leg_phases;            /* 1 per leg, [0, 1): stance below the duty factor */
    float* leg_swing_progress;    /* 1 per leg, [0, 1] while swinging, 0 in stance */
    uint8_t* leg_in_stance;       /* 1 per leg: 1 planted, 0 swinging */
    uint32_t leg_capacity;        /* legs the leg arrays hold */
} tarsus_pose;

/* Writes a creature's pose into the arrays. TARSUS_ERROR_BUFFER_TOO_SMALL (and nothing
   written) when a non-NULL array's capacity is below the layout's count. */
TARSUS_C_API tarsus_status tarsus_crowd_read_pose(const tarsus_crowd* crowd, tarsus_creature_id id,
                                                  tarsus_pose* pose);

/* Quality metrics accumulated over every step since creation or the last reset (see
   loco::Metrics in tarsus/locomotion/metrics.h). The struct grows as metrics are added. To add one:
   append the field at the end (never reorder, remove or retype a field; a comment with
   the unit), fill it in tarsus_crowd_metrics (capi/src/capi_crowd.cpp), add its line to
   the Python table (python/src/crowd.cpp) and a CHANGELOG line. Callers built against the
   older header pass their smaller struct_size and get the fields they know; callers
   built against the newer header running an older library get 0 in the new field and
   struct_size = the bytes that library filled. */
typedef struct tarsus_metrics {
    size_t struct_size;                 /* in: sizeof(tarsus_metrics); out: the bytes filled */
    double stance_slide_mm_max;         /* largest slide of a planted foot. unit: mm */
    double stance_slide_mm_mean;        /* mean over stance leg-frames. unit: mm */
    double penetration_mm_max;          /* deepest joint inside the ground (shortest way out). mm */
    double penetration_vertical_mm_max; /* the same, straight down only. unit: mm */
    double ik_error_mm_p99;             /* 99th percentile of foot-to-target after the solve. mm */
    double ik_error_mm_max;             /* largest foot-to-target distance. unit: mm */
    uint64_t overextension_count;       /* leg-frames whose target was beyond reach */
    uint64_t footstep_failures;         /* lift-offs without a valid footprint */
    uint64_t steps_taken;               /* completed swings, all creatures */
    double distance_m;                  /* distance walked by all bodies. unit: meter */
    uint64_t nan_count;                 /* non-finite pose values found (and repaired) */
    /* Plausibility (0.1.0 and later; see the README's tarsus-sim section). */
    double joint_limit_beyond_2deg_share; /* leg-frames with a joint > 2 deg outside, [0, 1] */
    double joint_limit_deg_max;           /* largest excess over a joint limit. unit: degree */
    double leg_contact_share;    /* creature-frames with two legs of one creature touching */
    double foot_order_swap_share; /* creature-frames with neighbouring feet out of order */
    double vertical_accel_g_max;  /* the body's largest vertical acceleration. unit: g */
    uint64_t body_overlap_pair_frames; /* pair-frames of two creatures' bodies overlapping */
    double goal_reached_share;    /* goals (or paths' ends) reached, of those set, [0, 1] */
    double progress_share;        /* distance made good over what top speed allows */
} tarsus_metrics;

TARSUS_C_API tarsus_status tarsus_crowd_metrics(const tarsus_crowd* crowd, tarsus_metrics* out);
TARSUS_C_API tarsus_status tarsus_crowd_reset_metrics(tarsus_crowd* crowd);
/* Hash of every creature's pose: equal for equal seeds and inputs on any thread count. */
TARSUS_C_API tarsus_status tarsus_crowd_pose_hash(const tarsus_crowd* crowd, uint64_t* out_hash);

#ifdef __cplusplus
} /* extern "C" */
#endif
