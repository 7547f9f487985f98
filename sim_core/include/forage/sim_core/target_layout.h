// Target layouts (docs/model.md, Targets): random, clustered, and partially
// clustered by CPFA-ARGoS's automatic-rank power law.
#ifndef FORAGE_SIM_CORE_TARGET_LAYOUT_H_
#define FORAGE_SIM_CORE_TARGET_LAYOUT_H_

#include <string>
#include <vector>

#include "forage/sim_core/config.h"
#include "forage/sim_core/rng.h"

namespace forage::sim {

// One placed square cluster: `count` targets filling a `side` x `side` grid
// row by row from `corner` (+x, then +y), so the last row may be partial.
struct ClusterRecord {
  int level = 0;  // power-law level (0 = the largest clusters); 0 otherwise
  int side = 1;
  int count = 1;
  Point corner;
};

struct TargetLayout {
  std::vector<Point> targets;  // centres, m
  std::vector<ClusterRecord> clusters;
};

// The automatic-rank plan for N targets: R = p + 1 levels for the smallest
// p >= 1 with 4^p (p + 1) >= N; level h holds up to 4^h clusters of side
// 2^(R-1-h) and quotas[h] targets. The quotas sum to N.
struct PowerLawPlan {
  int levels = 0;
  std::vector<int> quotas;
  std::vector<int> sides;         // cluster side per level
  std::vector<int> max_clusters;  // 4^h per level
};
PowerLawPlan PlanPartiallyClustered(int n);

// Draws a layout for the config's distribution and target count. Targets keep
// 2 x target_radius from each other, nest_radius + target_radius from every
// nest centre, and lie inside the forage range shrunk by target_radius. A
// cluster that fails `placement_tries` times redraws the whole layout; after
// `layout_attempts` redraws it fails. Returns false and sets *error then.
[[nodiscard]] bool MakeTargetLayout(const TrialConfig& config, Rng& rng, TargetLayout* out,
                                    std::string* error);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_TARGET_LAYOUT_H_
