// Summaries of a set of trials: the paper's per-trial figures and their mean
// and standard deviation, as text or as the JSON document SimRunReport
// (reports.proto, docs/outputs.md).
#ifndef FORAGE_WORKER_REPORTS_TRIAL_SUMMARY_H_
#define FORAGE_WORKER_REPORTS_TRIAL_SUMMARY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "forage/proto/forage.pb.h"
#include "forage/proto/reports.pb.h"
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
// `stat` as a FigureSummary: mean left out when n = 0, sd when n < 2.
void ToProto(const Stat& stat, pb::FigureSummary* out);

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
  std::string build_id;
  std::string config_name;
  std::string algorithm;  // "CPFA" / "MPFA"
  uint64_t seed = 0;
  std::vector<uint64_t> trial_seeds;
  std::vector<sim::TrialMetrics> trials;
  pb::ExperimentConfig setting;  // as run; written with every default filled in
  pb::Genome genome;             // the genome that was run
};

// The config as a report records it: with the trials and seed that ran, and
// without its own genome (the report names the genome that ran).
pb::ExperimentConfig SettingAsRun(const pb::ExperimentConfig& config, int64_t trials,
                                  uint64_t seed);
// "CPFA" or "MPFA".
std::string AlgorithmName(const sim::TrialConfig& trial);

// A table of the trials, then mean ± sd of every figure.
std::string FormatReportText(const RunReport& report);
// Summarize() of one figure over the report's trials.
Stat FigureStat(const RunReport& report, Figure f);

// The report as a SimRunReport: the setting and genome, each trial's figures
// (per robot, per nest and per minute included) and their summary. A figure
// that is not defined (NaN) is left out.
std::string FormatReportJson(const RunReport& report);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_REPORTS_TRIAL_SUMMARY_H_
