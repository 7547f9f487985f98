#include "forage/worker/trials/trial_executor.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

namespace forage::worker {

struct TrialExecutor::Task {
  uint64_t id = 0;
  sim::TrialConfig config;
  sim::Genome genome;
  std::vector<uint64_t> seeds;
  std::vector<sim::TrialResult> results;
  size_t remaining = 0;
  bool cancelled = false;
  std::chrono::steady_clock::time_point submitted;
};

TrialExecutor::TrialExecutor(int threads) {
  event_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  for (int t = 0; t < std::max(1, threads); ++t) pool_.emplace_back([this] { Loop(); });
}

TrialExecutor::~TrialExecutor() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
    jobs_.clear();
  }
  cv_.notify_all();
  for (std::thread& t : pool_) t.join();
  close(event_fd_);
}

void TrialExecutor::Submit(uint64_t task_id, const sim::TrialConfig& config,
                           const sim::Genome& genome, const std::vector<uint64_t>& seeds) {
  auto task = std::make_shared<Task>();
  task->id = task_id;
  task->config = config;
  task->genome = genome;
  task->seeds = seeds;
  task->results.resize(seeds.size());
  task->remaining = seeds.size();
  task->submitted = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> lock(mu_);
    live_.push_back(task);
    for (size_t i = 0; i < seeds.size(); ++i) jobs_.push_back({task, i});
  }
  cv_.notify_all();
}

void TrialExecutor::Loop() {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
      if (stop_) return;
      job = std::move(jobs_.front());
      jobs_.pop_front();
      if (job.task->cancelled) continue;
    }
    Task& task = *job.task;
    sim::TrialResult result = sim::RunTrial(task.config, task.genome, task.seeds[job.trial]);
    bool done = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      task.results[job.trial] = std::move(result);
      done = --task.remaining == 0 && !task.cancelled;
      if (done) {
        CompletedTask c;
        c.task_id = task.id;
        c.trials = std::move(task.results);
        c.seeds = task.seeds;
        c.fitness_count = task.config.model.fitness_count;
        c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - task.submitted)
                        .count();
        completed_.push_back(std::move(c));
        live_.erase(std::remove(live_.begin(), live_.end(), job.task), live_.end());
      }
    }
    if (done) {
      const uint64_t one = 1;
      ssize_t ignored = write(event_fd_, &one, sizeof one);
      (void)ignored;
    }
  }
}

std::vector<CompletedTask> TrialExecutor::TakeCompleted() {
  uint64_t count = 0;
  ssize_t ignored = read(event_fd_, &count, sizeof count);  // reset; nonblocking
  (void)ignored;
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<CompletedTask> out;
  out.swap(completed_);
  return out;
}

std::vector<uint64_t> TrialExecutor::CancelAll() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<uint64_t> ids;
  for (const auto& task : live_) {
    task->cancelled = true;
    ids.push_back(task->id);
  }
  live_.clear();
  jobs_.clear();
  for (const CompletedTask& c : completed_) ids.push_back(c.task_id);
  completed_.clear();
  return ids;
}

size_t TrialExecutor::outstanding() const {
  std::lock_guard<std::mutex> lock(mu_);
  return live_.size() + completed_.size();
}

}  // namespace forage::worker
