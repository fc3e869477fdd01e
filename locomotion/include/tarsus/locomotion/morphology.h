#pragma once
// Creature descriptions: the plain data a creature file holds (engine/io parses the
// JSON into these structs; code can also build them directly). Everything here is
// in the creature's body space:
//   x = right, y = up (the creature's own up, not the world's), z = forward;
//   right-handed (x × y = z). unit: meter, radian, second unless stated.
// A description is validated by validateCreature() before a Creature is built.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tarsus/core/math.h"
#include "tarsus/core/result.h"

namespace tarsus::loco {

/// Bounds every creature file must keep (validateCreature checks them; the frame's
/// per-leg and per-creature scratch is sized by them, so nothing is silently cut off).
inline constexpr size_t kMinSegmentsPerLeg = 2;
inline constexpr size_t kMaxSegmentsPerLeg = 6;
inline constexpr size_t kMaxLegsPerCreature = 1024;
inline constexpr size_t kMaxBodySegments = 256;
inline constexpr size_t kMaxBodyParts = 256;

enum class JointKind : uint8_t {
    kFree,   ///< no limit
    kHinge,  ///< one axis, with an angle range
    kCone,   ///< ball and socket within a (possibly elliptical) cone, with twist limits
};

/// The constraint of the joint at the start of a segment (the joint that moves it).
struct JointDesc {
    JointKind kind = JointKind::kHinge;
    /// Hinge axis, in the leg frame: x = outward (from hip toward the rest foot, in the
    /// body's horizontal plane), y = body up, z = x × y. Default: the leg's pitch axis,
    /// so positive angles lift the segment. Unit vector.
    vec3 axis_lf{0.0f, 0.0f, 1.0f};
    /// Hinge range relative to the rest pose. unit: radian; min <= max, within [-pi, pi].
    float min_rad = -kPi / 2;
    float max_rad = kPi / 2;
    /// Cone half-angles about the rest direction of the segment: x across the leg
    /// (horizontal swing), y along the pitch (up/down). Equal values make a circular
    /// cone. unit: radian, in (0, pi].
    float cone_x_rad = kPi / 3;
    float cone_y_rad = kPi / 3;
    /// Twist about the segment's own axis. unit: radian; min <= max.
    float twist_min_rad = -kPi / 6;
    float twist_max_rad = kPi / 6;
};

struct SegmentDesc {
    float length_m = 0.1f;   ///< bone length. unit: meter; > 0
    float radius_m = 0.01f;  ///< drawing and clearance radius. unit: meter; > 0
    JointDesc joint;         ///< the joint at the segment's proximal end
};

enum class Side : int8_t { kLeft = -1, kCenter = 0, kRight = 1 };

struct LegDesc {
    std::string name;                      ///< e.g. "R1" (right front); unique in the creature
    Side side = Side::kRight;              ///< which side of the body; mirrored pairs get kLeft
    uint32_t body_segment = 0;             ///< body segment the hip is attached to (0 = front)
    vec3 hip_bs{0.1f, 0.0f, 0.0f};         ///< hip attachment, in the body segment's space. unit: m
    vec3 rest_foot_bs{0.3f, -0.1f, 0.0f};  ///< foot at rest, standing. unit: meter
    vec3 bend_hint_bs{0.0f, 1.0f, 0.0f};   ///< direction the knees bend toward (up and out)
    float foot_radius_m = 0.02f;           ///< no other foot may land within this circle. unit: m
    std::vector<SegmentDesc> segments;     ///< 2 to 6 segments, hip to foot
};

/// One ellipsoid of the body, for drawing and for ground clearance of the body.
struct BodyPartDesc {
    vec3 center_bs{0.0f};              ///< unit: meter
    vec3 radii_m{0.1f, 0.05f, 0.15f};  ///< half-extents along x, y, z. unit: meter; > 0
    uint32_t body_segment = 0;         ///< segment it belongs to
};

struct BodyDesc {
    std::vector<BodyPartDesc> parts;  ///< at least one
    /// Number of body segments (1 for a rigid body; a centipede has many). Segment k
    /// follows the path of the front segment at arc length k * segment_spacing_m.
    uint32_t segment_count = 1;
    float segment_spacing_m = 0.0f;     ///< unit: meter; > 0 when segment_count > 1
    float standing_height_m = 0.1f;     ///< pelvis height above flat ground at rest. unit: m
    uint32_t color_rgba = 0xFF3A3A3Au;  ///< drawing colour, 0xAABBGGRR
};

/// Limits of the character controller, per creature.
struct MotionLimits {
    float max_speed_mps = 0.5f;        ///< unit: m/s; > 0
    float max_accel_mps2 = 1.0f;       ///< unit: m/s²; > 0
    float max_turn_rate_radps = 1.5f;  ///< unit: rad/s; > 0
    float max_slope_rad = 0.6f;        ///< steepest ground a foot may land on; (0, pi/2]
    /// Walking direction in body space when driven "forward": (0,0,1) for most,
    /// (1,0,0) for a crab, which walks sideways.
    vec3 preferred_direction_bs{0.0f, 0.0f, 1.0f};
};

struct CreatureDesc {
    std::string name;  ///< e.g. "spider"
    BodyDesc body;
    std::vector<LegDesc> legs;  ///< all legs, mirrored pairs expanded; 1 or more
    MotionLimits limits;
    std::string default_gait = "tripod";  ///< gait name (see gait.h) used when none is given
};

/// Checks every field (positive lengths, 2..6 segments, unit axes, ranges, finite
/// values, unique leg names, body segment indices in range). Errors name the field as
/// a path, e.g. "legs[3].segments[1].length_m: must be > 0, got -2".
Status validateCreature(const CreatureDesc& desc);

/// The mirror image of a leg across the body's x = 0 plane (side flipped, name given).
LegDesc mirrorLeg(const LegDesc& leg, std::string mirrored_name);

/// Sum of segment lengths: the leg's full reach from the hip. unit: meter
float legReach(const LegDesc& leg);

}  // namespace tarsus::loco
