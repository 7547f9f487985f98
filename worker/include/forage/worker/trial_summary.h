// Summaries of a set of trials: the paper's per-trial figures and their mean
// and standard deviation, as text or JSON.
#ifndef FORAGE_WORKER_TRIAL_SUMMARY_H_
#define FORAGE_WORKER_TRIAL_SUMMARY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "forage/sim_core/metrics.h"

namespace forage::worker {

// Mean and sample standard deviation (n - 1) over the finite values; NaN
// values (e.g. per-target times of a trial that delivered nothing) are skipped
// and `n` says how many were used.
struct Stat {
  double mean = 0.0;
  double sd = 0.0;
  int n = 0;
};
Stat Summarize(const std::vector<double>& values);

// The figures reported per trial, in this order, with their names.
enum class Figure : int {
  kDeliveries,
  kPickups,
  kForagingRate,                // targets per robot per minute
  kCollisionPerRobotPerTarget,  // s
  kTravelPerRobotPerTarget,     // s
  kSearchPerRobotPerTarget,     // s
  kCollisionSeconds,            // summed over robots
  kTravelSeconds,
  kSearchSeconds,
  kCount
};
const char* FigureName(Figure f);
double FigureValue(const sim::TrialMetrics& m, Figure f);

struct RunReport {
  std::string config_name;
  std::string algorithm;  // "CPFA" / "MPFA"
  uint64_t seed = 0;
  std::vector<uint64_t> trial_seeds;
  std::vector<sim::TrialMetrics> trials;
};

// A table of the trials, then mean ± sd of every figure.
std::string FormatReportText(const RunReport& report);
// {"config":..., "trials":[{per-trial figures, per robot, per nest, per minute}],
//  "summary":{figure:{"mean":..,"sd":..,"n":..}}}. NaN is written as null.
std::string FormatReportJson(const RunReport& report);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_TRIAL_SUMMARY_H_
