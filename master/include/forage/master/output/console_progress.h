// Progress on the console: one line per generation on stdout and in the run's
// log file (generation, best, mean, diversity, evaluations per second,
// workers, ETA) and, when stderr is a terminal, a live bar for the generation
// in progress, drawn through terminal.h so that log records never garble it.
#ifndef FORAGE_MASTER_OUTPUT_CONSOLE_PROGRESS_H_
#define FORAGE_MASTER_OUTPUT_CONSOLE_PROGRESS_H_

#include <chrono>
#include <functional>

#include "forage/master/run/evolution.h"

namespace forage::master {

class ConsoleProgress : public ProgressListener {
 public:
  // `workers` reports the live worker count; `generation_limit` is the GA's.
  ConsoleProgress(int generation_limit, std::function<int()> workers);

  void GenerationStarted(int generation, int population, int reused) override;
  void EvaluationDone(int done, int population) override;
  void GenerationDone(const GenerationStats& stats, double best_so_far, int evaluated_now,
                      StopReason stop) override;

 private:
  using Clock = std::chrono::steady_clock;
  int generation_limit_;
  std::function<int()> workers_;
  bool tty_;
  int generation_ = 0;
  Clock::time_point generation_start_, session_start_;
  int generations_this_session_ = 0;
  int64_t evaluations_this_session_ = 0;
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_OUTPUT_CONSOLE_PROGRESS_H_
