#pragma once
/* What tests/capi/capi_calls.c, compiled as C, does through tarsus's C API and reports
   back to the Catch2 driver (capi_test.cpp), which checks the numbers against the quality
   bars. Plain C declarations, usable from C++. */

#include <stddef.h>
#include <stdint.h>

#include "tarsus/c/tarsus.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A spider's walk to a goal on a terrain built from triangles. */
typedef struct capi_walk {
    tarsus_status status;   /* TARSUS_OK unless a call failed */
    char error[512];        /* that call's tarsus_last_error() */
    tarsus_metrics metrics; /* the crowd's, after the walk */
    uint32_t leg_count;
    uint32_t min_touchdowns; /* touch-downs of the leg that stepped least */
    float start_distance_m;  /* planar distance to the goal at the start and the end */
    float end_distance_m;
    int finite; /* 1 when every joint read back was finite */
    uint64_t pose_hash;
} capi_walk;

/* hills: 0 flat ground, 1 rolling hills one standing height high (phase from the seed). */
void capi_walk_spider(uint64_t seed, int hills, capi_walk* out);

/* One call made with bad input, and what came back. */
typedef struct capi_bad_call {
    const char* group; /* "null handle", "not finite", "bad file", "ids and sizes", "values" */
    const char* call;  /* what was done, e.g. "set_goal(NaN)" */
    tarsus_status expected;
    tarsus_status got;
    char message[512];        /* tarsus_last_error() after it */
    const char* must_mention; /* a word the message must hold (a field, a file), or NULL */
} capi_bad_call;

/* Makes every bad call, then checks that the crowd still steps. Returns how many calls
   were written (at most capacity); *still_works is 1 when the crowd stepped afterwards
   with no NaN and the spider still there. */
size_t capi_bad_calls(const char* bad_creature_file, capi_bad_call* out, size_t capacity,
                      int* still_works);

/* Size rules of versioned structs: a caller with a longer struct (a newer header) gets its
   unknown tail zeroed and struct_size set to what was filled; a too short one an error.
   Returns 1 when every rule held, else 0 with the broken one in `failure`. */
int capi_struct_sizes(char* failure, size_t capacity);

/* A crowd outlives the handle of its world: destroying the world first is allowed. */
int capi_world_released_first(char* failure, size_t capacity);

/* Obstacles added, moved by hand and scripted, as raycasts see them. */
int capi_obstacles(char* failure, size_t capacity);

/* tarsus_version() is the header's TARSUS_VERSION_STRING. */
int capi_version_matches(void);

#ifdef __cplusplus
}
#endif
