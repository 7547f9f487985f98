// The clusters a config's target distribution asks for, before any is
// placed: pure arithmetic of the config, shared by the layout (which places
// them) and the config's validation (which checks that each can fit).
#ifndef FORAGE_SIM_CORE_SRC_CLUSTER_SPECS_H_
#define FORAGE_SIM_CORE_SRC_CLUSTER_SPECS_H_

#include <vector>

#include "forage/sim_core/config.h"

namespace forage::sim {

// A cluster to place: side and how many targets it holds.
struct ClusterSpec {
  int level;
  int side;
  int count;
};

// Every cluster of the config's distribution and target count, largest first.
std::vector<ClusterSpec> ClusterSpecs(const TrialConfig& config);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_SRC_CLUSTER_SPECS_H_
