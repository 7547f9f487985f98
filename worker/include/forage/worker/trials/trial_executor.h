// Runs the trials of queued tasks on a fixed pool of threads, trial by trial,
// so that one task's trials spread over all threads and many small tasks keep
// every thread busy. Completion is signalled on an eventfd that the I/O loop
// polls next to its ZeroMQ socket.
//
// Submit / TakeCompleted / CancelAll are called from one thread (the worker's
// I/O thread); the pool threads only run trials.
#ifndef FORAGE_WORKER_TRIALS_TRIAL_EXECUTOR_H_
#define FORAGE_WORKER_TRIALS_TRIAL_EXECUTOR_H_

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "forage/sim_core/config.h"
#include "forage/sim_core/world.h"

namespace forage::worker {

struct CompletedTask {
  uint64_t task_id = 0;
  std::vector<sim::TrialResult> trials;  // by trial index
  std::vector<uint64_t> seeds;           // the trial seeds, by trial index
  double seconds = 0.0;                  // wall time from submit to completion
  // What each trial's fitness counts: the submitted config's model.fitness_count.
  sim::FitnessCount fitness_count = sim::FitnessCount::kDeliveries;
};

class TrialExecutor {
 public:
  // Starts `threads` threads (>= 1).
  explicit TrialExecutor(int threads);
  // Cancels everything and joins the threads.
  ~TrialExecutor();
  TrialExecutor(const TrialExecutor&) = delete;
  TrialExecutor& operator=(const TrialExecutor&) = delete;

  // Queues one trial per seed. REQUIRES: sim::Validate(config) is empty.
  void Submit(uint64_t task_id, const sim::TrialConfig& config, const sim::Genome& genome,
              const std::vector<uint64_t>& seeds);
  // Readable when TakeCompleted() has something.
  int notify_fd() const { return event_fd_; }
  std::vector<CompletedTask> TakeCompleted();
  // Drops every task not yet completed (trials already running finish, and
  // their results are discarded); returns their ids.
  std::vector<uint64_t> CancelAll();
  // Tasks submitted and not yet taken or cancelled.
  size_t outstanding() const;
  int threads() const { return static_cast<int>(pool_.size()); }

 private:
  struct Task;
  struct Job {
    std::shared_ptr<Task> task;
    size_t trial;
  };
  void Loop();

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  std::vector<std::shared_ptr<Task>> live_;  // submitted, not completed or cancelled
  std::vector<CompletedTask> completed_;
  bool stop_ = false;
  int event_fd_ = -1;
  std::vector<std::thread> pool_;
};

}  // namespace forage::worker

#endif  // FORAGE_WORKER_TRIALS_TRIAL_EXECUTOR_H_
