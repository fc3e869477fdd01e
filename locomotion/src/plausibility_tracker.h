#pragma once
// Internal. Feeds the plausibility measures (plausibility.h) from the crowd's frame and
// accumulates them into the metrics. The crowd calls, in this order each step:
//   prepare()          serial, before the parallel part: binds creatures to their models'
//                      derived tables (built once per model) and sizes the snapshot;
//   measureCreature()  for each creature of a block, after its last stage (read-only);
//   measureCrowd()     after the parallel part: the cross-creature measures, over the
//                      creatures' poses and the bounding spheres measureCreature wrote.
// and add() / remove() mirror Crowd::spawn and Crowd::remove (which moves the last
// creature into the removed slot). Everything it keeps between frames (heights, tilt,
// progress) lives here, one History per creature, not in Creature. Results depend on no
// thread count or block split: per-creature sampling is keyed on the creature's own frame
// counter and id, and every accumulation is an integer sum or maximum.

#include <memory>
#include <span>
#include <unordered_map>
#include <vector>

#include "plausibility.h"
#include "tarsus/locomotion/metrics.h"

namespace tarsus::loco {

struct Creature;
struct CreatureModel;
struct CrowdTables;
struct LegArrays;

class PlausibilityTracker {
public:
    PlausibilityTracker();
    ~PlausibilityTracker();

    void add();                              ///< a creature was appended
    void remove(size_t index, size_t last);  ///< creature `last` moved into `index`, then popped
    void prepare(const CrowdTables& tables);
    /// One creature (index in the crowd's dense order) after its frame.
    void measureCreature(size_t index, const Creature& c, const LegArrays& L, float dt_s,
                         MetricsBlock& mb);
    /// Body-body overlaps, joints inside other bodies, feet of different creatures
    /// touching, over the pairs plaus::SphereGrid finds among the bounding spheres; parallel
    /// over its cells; merges into `out`.
    void measureCrowd(const CrowdTables& tables, MetricsAccumulator& out);
    size_t bytes() const;

    struct Tables;   // per model
    struct History;  // per creature

private:
    std::unordered_map<const CreatureModel*, std::unique_ptr<Tables>> tables_;
    std::vector<std::shared_ptr<const CreatureModel>> keep_;  // models the tables refer to
    std::vector<History> history_;
    std::vector<vec4> bounds_;  // per creature: bounding sphere of joints and body parts
    plaus::SphereGrid grid_;    // the crowd pass's broad phase, over bounds_
    struct CrowdScratch;
    std::unique_ptr<CrowdScratch> scratch_;  // the crowd pass's poses, per thread
};

}  // namespace tarsus::loco
