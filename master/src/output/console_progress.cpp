#include "forage/master/output/console_progress.h"

#include <unistd.h>

#include <cstdio>
#include <string>

#include "forage/master/output/terminal.h"

namespace forage::master {

namespace {
std::string Duration(double seconds) {
  char buf[32];
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lds", s);
  }
  return buf;
}
}  // namespace

ConsoleProgress::ConsoleProgress(int generation_limit, std::function<int()> workers)
    : generation_limit_(generation_limit),
      workers_(std::move(workers)),
      tty_(BarEnabled()),
      session_start_(Clock::now()) {}

void ConsoleProgress::GenerationStarted(int generation, int population, int reused) {
  generation_ = generation;
  generation_start_ = Clock::now();
  EvaluationDone(reused, population);
}

void ConsoleProgress::EvaluationDone(int done, int population) {
  if (!tty_) return;
  constexpr int kWidth = 30;
  const int filled = population > 0 ? done * kWidth / population : kWidth;
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kWidth, '.');
  char text[160];
  std::snprintf(text, sizeof text, "  generation %d [%s] %d/%d, %d worker(s)", generation_,
                bar.c_str(), done, population, workers_ ? workers_() : 0);
  ShowBar(text);
}

void ConsoleProgress::GenerationDone(const GenerationStats& stats, double best_so_far,
                                     int evaluated_now, StopReason stop) {
  const double took = std::chrono::duration<double>(Clock::now() - generation_start_).count();
  ++generations_this_session_;
  evaluations_this_session_ += evaluated_now;
  const double session = std::chrono::duration<double>(Clock::now() - session_start_).count();
  const double per_generation = session / generations_this_session_;
  const int left = stop == StopReason::kContinue ? generation_limit_ - stats.generation : 0;
  char line[320];
  std::snprintf(line, sizeof line,
                "generation %3d/%d  best %9.3f  mean %9.3f  diversity %.4f  best so far %9.3f  "
                "%6.1f evals/s  %d worker(s)  ETA %s%s",
                stats.generation, generation_limit_, stats.best, stats.mean, stats.diversity,
                best_so_far, took > 0 ? evaluated_now / took : 0.0, workers_ ? workers_() : 0,
                left <= 0                   ? "0s"
                : left * per_generation < 1 ? "< 1s"
                                            : ("≤ " + Duration(left * per_generation)).c_str(),
                stop == StopReason::kConverged         ? "  (converged)"
                : stop == StopReason::kGenerationLimit ? "  (generation limit)"
                                                       : "");
  PrintProgressLine(line);
}

}  // namespace forage::master
