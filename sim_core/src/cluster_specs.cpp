#include "cluster_specs.h"

#include <algorithm>

#include "forage/sim_core/target_layout.h"

namespace forage::sim {

PowerLawPlan PlanPartiallyClustered(int n) {
  PowerLawPlan plan;
  int p = 1;
  auto capacity = [](int q) { return (1LL << (2 * q)) * (q + 1); };  // 4^q (q + 1)
  while (capacity(p) < n) ++p;
  const int levels = p + 1;
  plan.levels = levels;
  plan.quotas.assign(static_cast<size_t>(levels), n / levels);
  if (n % levels != 0) {
    const int base = n / levels + 1;
    for (int h = 1; h < levels; ++h) plan.quotas[static_cast<size_t>(h)] = base;
    plan.quotas[0] = base - static_cast<int>((capacity(p) - n) % levels);
  }
  for (int h = 0; h < levels; ++h) {
    plan.sides.push_back(1 << (levels - 1 - h));
    plan.max_clusters.push_back(1 << (2 * h));
  }
  return plan;
}

std::vector<ClusterSpec> ClusterSpecs(const TrialConfig& config) {
  std::vector<ClusterSpec> specs;
  const int n = config.targets;
  switch (config.distribution) {
    case TargetDistribution::kRandom:
      specs.assign(static_cast<size_t>(n), ClusterSpec{0, 1, 1});
      break;
    case TargetDistribution::kClustered:
      for (int side = config.model.cluster_side, per = side * side, left = n; left > 0;
           left -= per) {
        specs.push_back({0, side, std::min(per, left)});
      }
      break;
    case TargetDistribution::kPowerLawCopies: {
      // 4 levels, from the largest clusters down: copies x 4^i clusters of side 2^(3 - i).
      const int copies = n / 256;
      for (int level = 0; level < 4; ++level) {
        const int side = 1 << (3 - level);
        for (int k = 0; k < copies * (1 << (2 * level)); ++k) {
          specs.push_back({level, side, side * side});
        }
      }
      break;
    }
    case TargetDistribution::kPartiallyClustered: {
      if (n == 0) break;
      const PowerLawPlan plan = PlanPartiallyClustered(n);
      for (int h = 0; h < plan.levels; ++h) {
        const int side = plan.sides[static_cast<size_t>(h)];
        int left = plan.quotas[static_cast<size_t>(h)];
        for (int k = 0; k < plan.max_clusters[static_cast<size_t>(h)] && left > 0; ++k) {
          const int count = std::min(side * side, left);
          specs.push_back({h, side, count});
          left -= count;
        }
      }
      break;
    }
  }
  return specs;
}

}  // namespace forage::sim
