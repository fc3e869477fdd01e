#pragma once
// A ground that answers every query as another does but has no broad phase: boxClear is
// always false, so every capsule, line and feeler is traced. Runs on it and on the ground
// itself must agree in everything but the rays cast.

#include "tarsus/world/ground_query.h"

namespace tarsus::loco::test {

class NoBroadPhase final : public world::GroundQuery {
public:
    explicit NoBroadPhase(const world::GroundQuery& inner) : inner_(inner) {}
    world::RayHit raycast(const world::Ray& r) const override { return inner_.raycast(r); }
    void raycastBatch(std::span<const world::Ray> r, std::span<world::RayHit> out) const override {
        inner_.raycastBatch(r, out);
    }
    world::Clearance segmentClearance(const vec3& a, const vec3& b, float radius) const override {
        return inner_.segmentClearance(a, b, radius);
    }
    bool segmentClear(const vec3& a, const vec3& b, float radius) const override {
        return inner_.segmentClear(a, b, radius);
    }
    mat4 geometryTransform(uint32_t id) const override { return inner_.geometryTransform(id); }
    bool geometryMoves(uint32_t id) const override { return inner_.geometryMoves(id); }
    std::span<const world::MovingHazard> movingHazards() const override {
        return inner_.movingHazards();
    }
    uint64_t staticVersion() const override { return inner_.staticVersion(); }

private:
    const world::GroundQuery& inner_;
};

}  // namespace tarsus::loco::test
