// PelvisController.
//
// Design note. Abdul Karim et al. 2013 (section 7) place the body from the terrain and
// from the legs. Here the target height along the creature's up is a blend of (a) rays
// under the body (centre, front, back: the front one lets the body start rising before
// a step) and (b) the height at the body centre of a least-squares plane through the
// feet in stance, plus the standing height; the target tilt is the blend of that plane's
// normal and the ground normal, limited. Height follows its target through a critically
// damped spring (no overshoot onto a step) whose acceleration is clamped (the body never
// jumps in a frame: the legs absorb the difference) and which a floor may hold up, tilt
// through an exponential follower; both are frame-rate independent. The body rolls into turns in
// proportion to the centripetal acceleration (speed × yaw rate) and sinks a little while legs are
// in swing (bob).

#include "tarsus/locomotion/pelvis.h"

#include <algorithm>
#include <cmath>

namespace tarsus::loco {

bool fitPlane(std::span<const vec3> pts, const vec3& up, const vec3& center, float* h_out,
              vec3* n_out) {
    if (pts.size() < 3) return false;
    const vec3 e1 = anyPerpendicular(up);
    const vec3 e2 = glm::cross(up, e1);
    // h = a + b u + c v, normal equations in doubles around the centre.
    double s[3][3] = {}, t[3] = {};
    for (const vec3& p : pts) {
        const vec3 d = p - center;
        const double u = glm::dot(d, e1), v = glm::dot(d, e2), h = glm::dot(d, up);
        const double row[3] = {1.0, u, v};
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) s[i][j] += row[i] * row[j];
            t[i] += row[i] * h;
        }
    }
    const double det = s[0][0] * (s[1][1] * s[2][2] - s[1][2] * s[2][1]) -
                       s[0][1] * (s[1][0] * s[2][2] - s[1][2] * s[2][0]) +
                       s[0][2] * (s[1][0] * s[2][1] - s[1][1] * s[2][0]);
    // Collinear feet: the determinant vanishes relative to the spread squared.
    const double scale = s[1][1] + s[2][2];
    if (!(std::abs(det) > 1e-9 * scale * scale * s[0][0]) || !std::isfinite(det)) return false;
    double x[3];
    for (int k = 0; k < 3; ++k) {
        double m[3][3];
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) m[i][j] = j == k ? t[i] : s[i][j];
        const double dk = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                          m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                          m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        x[k] = dk / det;
    }
    // Nearly collinear feet (a strip narrower than kMinAspect of its length) do not fix a
    // plane either: its tilt across the strip is noise, and extrapolated to the body's
    // centre it threw a beetle's pelvis 0.7 m down in a frame (feet on a platform 2 cm
    // above the ground and one beside it).
    const double n_pts = s[0][0];
    const double mu = s[0][1] / n_pts, mv = s[0][2] / n_pts;
    const double cuu = s[1][1] / n_pts - mu * mu, cvv = s[2][2] / n_pts - mv * mv,
                 cuv = s[1][2] / n_pts - mu * mv;
    const double half_tr = 0.5 * (cuu + cvv);
    const double root = std::sqrt(std::max(0.0, half_tr * half_tr - (cuu * cvv - cuv * cuv)));
    constexpr double kMinAspect = 0.1;
    if (!(half_tr - root >= kMinAspect * kMinAspect * (half_tr + root))) return false;
    const vec3 n = safeNormalize(up - e1 * float(x[1]) - e2 * float(x[2]), up);
    if (!isFinite(n) || !std::isfinite(x[0])) return false;
    // Beyond the feet's hull the plane is extrapolated: its height there stays within the
    // feet's own range of heights, widened by that range on each side.
    double lo = 1e300, hi = -1e300;
    for (const vec3& p : pts) {
        const double hp = glm::dot(p - center, up);
        lo = std::min(lo, hp);
        hi = std::max(hi, hp);
    }
    *h_out = float(std::clamp(x[0], 2.0 * lo - hi, 2.0 * hi - lo));
    *n_out = n;
    return true;
}

quat updatePelvis(const PelvisSettings& ps, const PelvisInput& in, float dt, PelvisState& st) {
    const vec3 up = safeNormalize(in.up_ws, vec3(0, 1, 0));
    dt = std::isfinite(dt) ? std::clamp(dt, 0.0f, 0.1f) : 0.0f;

    // Target height and normal.
    float ground_h = 0.0f;
    int ground_n = 0;
    for (float h : in.ground_heights_m)
        if (std::isfinite(h)) {
            ground_h += h;
            ++ground_n;
        }
    float target_h = st.height_m - ps.standing_height_m;  // keep when nothing is known
    vec3 target_n = st.normal_ws;
    float plane_h = 0.0f;
    vec3 plane_n = up;
    const bool have_plane = fitPlane(in.stance_feet_ws, up, in.root_ws, &plane_h, &plane_n);
    const vec3 ground_n_ws = in.have_ground ? safeNormalize(in.ground_normal_ws, up) : up;
    if (ground_n > 0 && have_plane) {
        const float w = std::clamp(ps.feet_weight, 0.0f, 1.0f);
        target_h = (1.0f - w) * (ground_h / float(ground_n)) + w * plane_h;
        target_n = safeNormalize(ground_n_ws * (1.0f - w) + plane_n * w, up);
    } else if (ground_n > 0) {
        target_h = ground_h / float(ground_n);
        target_n = ground_n_ws;
    } else if (have_plane) {
        target_h = plane_h;
        target_n = plane_n;
    }
    // Limit the tilt.
    const float tilt = angleBetween(target_n, up);
    if (tilt > ps.max_tilt_rad) {
        const vec3 axis = safeNormalize(glm::cross(up, target_n), anyPerpendicular(up));
        target_n = glm::angleAxis(ps.max_tilt_rad, axis) * up;
    }
    const float bob = -ps.bob_m * std::clamp(in.swing_fraction, 0.0f, 1.0f);
    target_h += ps.standing_height_m + bob;

    // Critically damped spring on height (semi-implicit Euler, substeps for stability),
    // held above the floor, its acceleration clamped: a step or a boulder under a hip moves
    // the body over a few frames, never in one.
    const float w0 = kTwoPi * std::max(0.1f, ps.frequency_hz);
    const int sub = std::max(1, int(std::ceil(dt * w0 / 0.5f)));
    const float h = dt / float(sub);
    const float a_max = std::max(0.0f, ps.max_accel_mps2);
    const bool floor = in.have_floor && std::isfinite(in.floor_m) && h > 0.0f;
    for (int i = 0; i < sub; ++i) {
        float acc = w0 * w0 * (target_h - st.height_m) - 2.0f * w0 * st.height_rate_mps;
        if (floor) {
            // The slowest rate that still ends on the floor when braking at half the
            // largest acceleration (the other half covers one step's discretisation):
            // upward below the floor, the fastest allowed descent above it. The exact
            // discrete braking curve, so the body settles on the floor without chatter.
            const float e = in.floor_m - st.height_m, ab = 0.5f * a_max * h * h;
            const float v_floor = std::copysign(
                ab > 0.0f ? (std::sqrt(0.25f + 2.0f * std::abs(e) / ab) - 0.5f) * (ab / h) : 0.0f,
                e);
            acc = std::max(acc, (v_floor - st.height_rate_mps) / h);
        }
        acc = std::clamp(acc, -a_max, a_max);
        st.height_rate_mps += acc * h;
        st.height_m += st.height_rate_mps * h;
    }
    // Tilt follower.
    const float a = smoothingAlpha(dt, ps.tilt_tau_s);
    st.normal_ws = safeNormalize(st.normal_ws + (target_n - st.normal_ws) * a, up);
    // Lean into turns: roll toward the centre of the turn.
    const float lean_target = std::clamp(-ps.turn_lean * in.speed_mps * in.yaw_rate_radps,
                                         -ps.max_lean_rad, ps.max_lean_rad);
    st.lean_rad +=
        (std::isfinite(lean_target) ? lean_target - st.lean_rad : 0.0f) * smoothingAlpha(dt, 0.2f);
    if (!std::isfinite(st.height_m) || !std::isfinite(st.height_rate_mps)) {
        st.height_m = ps.standing_height_m;
        st.height_rate_mps = 0.0f;
    }
    if (!isFinite(st.normal_ws)) st.normal_ws = up;

    const mat3 frame = frameFromUpForward(st.normal_ws, in.forward_ws);
    const quat body = glm::quat_cast(frame);
    const quat roll = glm::angleAxis(st.lean_rad, frame[2]);
    return glm::normalize(roll * body);
}

}  // namespace tarsus::loco
