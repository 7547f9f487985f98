// RUN_DIR/progress.jsonl: one JSON line (reports.proto ProgressRecord, schema
// forage.progress/1) per stored generation, for dashboards and scripts that
// follow a run without opening its store. Appended across sessions; a line
// that cannot be written is logged as a warning and does not stop the run.
#ifndef FORAGE_MASTER_OUTPUT_PROGRESS_LOG_H_
#define FORAGE_MASTER_OUTPUT_PROGRESS_LOG_H_

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "forage/master/run/evolution.h"

namespace forage::master {

class ProgressLog : public ProgressListener {
 public:
  // Appends to `path`; `workers` reports the connected worker count.
  ProgressLog(std::string path, std::function<int()> workers);

  void GenerationStarted(int generation, int population, int reused) override;
  void EvaluationDone(int done, int population) override;
  void GenerationDone(const GenerationStats& stats, double best_so_far, int evaluated_now,
                      StopReason stop) override;

 private:
  using Clock = std::chrono::steady_clock;
  std::string path_;
  std::function<int()> workers_;
  Clock::time_point session_start_, generation_start_;
};

// Hands every event to each of `listeners`, in order. Does not own them.
class ProgressTee : public ProgressListener {
 public:
  explicit ProgressTee(std::vector<ProgressListener*> listeners);

  void GenerationStarted(int generation, int population, int reused) override;
  void EvaluationDone(int done, int population) override;
  void GenerationDone(const GenerationStats& stats, double best_so_far, int evaluated_now,
                      StopReason stop) override;

 private:
  std::vector<ProgressListener*> listeners_;
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_OUTPUT_PROGRESS_LOG_H_
