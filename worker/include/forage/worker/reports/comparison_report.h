// The report of forage-sim compare: two genomes run on the same trial seeds
// (so on the same targets and start poses), their deliveries and pickups per
// trial, and the paired statistics of the difference A - B in the fitness
// count (paired_comparison.h).
#ifndef FORAGE_WORKER_REPORTS_COMPARISON_REPORT_H_
#define FORAGE_WORKER_REPORTS_COMPARISON_REPORT_H_

#include <string>
#include <vector>

#include "forage/proto/reports.pb.h"
#include "forage/sim_core/metrics.h"

namespace forage::worker {

struct ComparedRun {
  std::string source;  // where the genome came from (the --genome file)
  pb::Genome genome;
  std::vector<sim::TrialMetrics> trials;  // one per seed, in seed order
};

// Everything but schema-independent inputs: the caller fills build_id,
// config, algorithm, seed and setting of the result.
// `count` is the config's model.fitness_count: what the difference counts.
// REQUIRES: a.trials.size() == b.trials.size() == seeds.size() >= 2.
pb::ComparisonReport MakeComparisonReport(const ComparedRun& a, const ComparedRun& b,
                                          const std::vector<uint64_t>& seeds,
                                          sim::FitnessCount count);

// For a terminal: each genome's mean ± sd of the fitness count, the
// difference with its 95 % CI,
// the paired t-test and the Wilcoxon signed-rank test.
std::string FormatComparisonText(const pb::ComparisonReport& report);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_REPORTS_COMPARISON_REPORT_H_
