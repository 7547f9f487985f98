#include "forage/master/output/progress_log.h"

#include <spdlog/spdlog.h>

#include <cstdio>

#include "forage/common/utc_time.h"
#include "forage/proto/json_document.h"
#include "forage/proto/reports.pb.h"

namespace forage::master {

namespace {

// Appends `line` and closes the file, so that a reader never waits on a
// buffer and a crash loses at most the line being written.
bool AppendLine(const std::string& path, const std::string& line) {
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (f == nullptr) return false;
  const bool written = std::fwrite(line.data(), 1, line.size(), f) == line.size();
  return std::fclose(f) == 0 && written;
}

}  // namespace

ProgressLog::ProgressLog(std::string path, std::function<int()> workers)
    : path_(std::move(path)),
      workers_(std::move(workers)),
      session_start_(Clock::now()),
      generation_start_(session_start_) {}

void ProgressLog::GenerationStarted(int, int, int) { generation_start_ = Clock::now(); }

void ProgressLog::EvaluationDone(int, int) {}

void ProgressLog::GenerationDone(const GenerationStats& stats, double best_so_far,
                                 int evaluated_now, StopReason stop) {
  const Clock::time_point now = Clock::now();
  const double took = std::chrono::duration<double>(now - generation_start_).count();
  pb::ProgressRecord r;
  r.set_schema(proto::kProgressSchema);
  r.set_utc(NowUtc());
  r.set_generation(stats.generation);
  r.set_best(stats.best);
  r.set_mean(stats.mean);
  r.set_worst(stats.worst);
  r.set_sd(stats.sd);
  r.set_diversity(stats.diversity);
  r.set_best_so_far(best_so_far);
  r.set_evaluated(evaluated_now);
  r.set_generation_s(took);
  r.set_elapsed_s(std::chrono::duration<double>(now - session_start_).count());
  r.set_evaluations_per_s(took > 0 ? evaluated_now / took : 0.0);
  r.set_workers(workers_ ? workers_() : 0);
  r.set_stop(StopReasonText(stop));
  if (!AppendLine(path_, proto::ToJsonLine(r))) {
    spdlog::warn("cannot append generation {} to {}", stats.generation, path_);
  }
}

ProgressTee::ProgressTee(std::vector<ProgressListener*> listeners)
    : listeners_(std::move(listeners)) {}

void ProgressTee::GenerationStarted(int generation, int population, int reused) {
  for (ProgressListener* l : listeners_) l->GenerationStarted(generation, population, reused);
}

void ProgressTee::EvaluationDone(int done, int population) {
  for (ProgressListener* l : listeners_) l->EvaluationDone(done, population);
}

void ProgressTee::GenerationDone(const GenerationStats& stats, double best_so_far,
                                 int evaluated_now, StopReason stop) {
  for (ProgressListener* l : listeners_) l->GenerationDone(stats, best_so_far, evaluated_now, stop);
}

}  // namespace forage::master
