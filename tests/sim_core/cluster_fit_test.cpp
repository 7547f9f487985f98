// A config whose clusters cannot fit in the forage range is refused when it
// is validated, not found out by every trial failing: validation refuses
// exactly the configs whose layout would fail for that reason.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "forage/sim_core/config.h"
#include "forage/sim_core/rng.h"
#include "forage/sim_core/target_layout.h"

namespace forage::sim {
namespace {

bool Names(const std::vector<ConfigProblem>& problems, const std::string& field) {
  for (const ConfigProblem& p : problems) {
    if (p.field == field) return true;
  }
  return false;
}

TEST_CASE("clusters too wide for the forage range are refused, naming the field",
          "[sim_core][config]") {
  for (double factor : {65535.0, 1e12, std::numeric_limits<double>::infinity()}) {
    INFO("cluster_spacing_factor " << factor);
    TrialConfig config;
    config.model.cluster_spacing_factor = factor;
    CHECK(Names(Validate(config), "model.cluster_spacing_factor"));
  }
  TrialConfig clustered;
  clustered.distribution = TargetDistribution::kClustered;
  clustered.model.cluster_side = 64;
  clustered.targets = 4096;
  clustered.model.cluster_spacing_factor = 100;
  CHECK(Names(Validate(clustered), "model.cluster_side"));
}

TEST_CASE("validation refuses exactly the layouts whose clusters cannot fit",
          "[sim_core][config]") {
  for (TargetDistribution d : {TargetDistribution::kRandom, TargetDistribution::kClustered,
                               TargetDistribution::kPartiallyClustered}) {
    for (double factor : {2.0, 10.0, 40.0, 80.0, 160.0, 320.0, 1000.0}) {
      TrialConfig config;
      config.distribution = d;
      config.targets = 64;
      config.model.cluster_spacing_factor = factor;
      INFO("distribution " << static_cast<int>(d) << ", factor " << factor);
      const bool valid = Validate(config).empty();
      Rng rng(7);
      TargetLayout layout;
      std::string error;
      const bool placed = MakeTargetLayout(config, rng, &layout, &error);
      const bool too_wide = error.find("does not fit inside the forage range") != std::string::npos;
      CHECK(valid == !too_wide);
      if (valid) CHECK((placed || !too_wide));
    }
  }
}

}  // namespace
}  // namespace forage::sim
