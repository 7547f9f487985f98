// The run report: one self-contained HTML page of a run (docs/outputs.md,
// Run reports) with its fitness and diversity per generation, each gene's
// spread in the population, the validation candidates with their 95 % CIs
// and which was exported, workers and evaluations per second, the stop
// reason, the config and, once the run has finished, the replay of the
// exported genome. `forage-master report` writes it from a store (a
// read-only copy will do); `evolve` rewrites RUN_DIR/report.html after every
// generation, and a page of an unfinished run reloads itself.
#ifndef FORAGE_MASTER_OUTPUT_RUN_REPORT_H_
#define FORAGE_MASTER_OUTPUT_RUN_REPORT_H_

#include <string>

#include "forage/master/run/evolution.h"
#include "forage/master/store/run_store.h"

namespace forage::master {

// The report of the run in `store`, whose directory is `dir` (progress.jsonl
// and replay.html are read from there when present). False with *error when
// the store or its config cannot be read, or no generation is stored yet.
[[nodiscard]] bool RunReportHtml(RunStore& store, const std::string& dir, std::string* html,
                                 std::string* error);

// Writes RUN_DIR/replay.html: the exported genome (RUN_DIR/best.json) on the
// run's setting, by `forage-sim replay` (the one beside forage-master, or
// $FORAGE_SIM). False with *error when it cannot.
[[nodiscard]] bool WriteRunReplay(const RunStore& store, const std::string& dir,
                                  std::string* error);

// Rewrites RUN_DIR/report.html after every stored generation. A report that
// cannot be written is a warning in the log; the run goes on.
class RunReportWriter : public ProgressListener {
 public:
  // `store` must outlive the writer.
  RunReportWriter(RunStore& store, std::string dir) : store_(store), dir_(std::move(dir)) {}

  void GenerationStarted(int, int, int) override {}
  void EvaluationDone(int, int) override {}
  void GenerationDone(const GenerationStats& stats, double best_so_far, int evaluated_now,
                      StopReason stop) override;
  // Writes it now (after the validation step and the exports, say).
  void Write();

 private:
  RunStore& store_;
  std::string dir_;
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_OUTPUT_RUN_REPORT_H_
