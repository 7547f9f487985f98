// The ZeroMQ evaluator: a ROUTER socket that workers (DEALER) connect to.
//
// Protocol (proto/PROTOCOL.md): a worker says hello with its build id and
// thread count and is welcomed, or refused with a reason; the master then
// keeps up to 2 x threads tasks queued on it. Heartbeats flow both ways every
// second; a worker silent for 3 intervals is dead and its tasks go back to the
// queue. A task that fails (error reply, or its worker dies) more than
// max_attempts times ends the run, naming the genome. A result is accepted
// once per (generation, individual); a duplicate is compared with the accepted
// one and a difference is logged as a determinism error. A frame that does not
// parse or validate is dropped, logged and counted, never a crash.
//
// Single-threaded: all calls from one thread (the master's main loop).
#ifndef FORAGE_MASTER_DISPATCHER_H_
#define FORAGE_MASTER_DISPATCHER_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "forage/master/evaluator.h"

namespace forage::master {

struct DispatcherOptions {
  std::string bind = "tcp://127.0.0.1:*";  // "*" port = any free port
  std::string run_id;
  std::string build_id;
  pb::ExperimentConfig config;  // sent with every task
  int heartbeat_ms = 1000;
  int liveness = 3;
  int max_attempts = 3;
  int64_t max_message_bytes = 64ll << 20;
  // Called on every turn of the event loop (at least every 100 ms).
  std::function<void()> on_turn;
  // Polled on every turn; true ends the batch with an "interrupted" error.
  std::function<bool()> interrupted;
  // Polled on every turn with the number of live workers; a non-empty answer
  // ends the batch with that error (the run cannot go on: no worker is left
  // and none will come).
  std::function<std::string(int live_workers)> hopeless;
  // Called after each accepted result: (done, total) of the batch.
  std::function<void(int, int)> on_progress;
  // The stored trials (serialized pb::TrialMetricsList) of an earlier
  // generation's evaluation, so that a late duplicate can be compared; empty
  // when there is none.
  std::function<std::string(int generation, int individual)> stored_trials;
};

struct DispatcherStats {
  int64_t frames_dropped = 0;      // did not parse, wrong version, bad shape
  int64_t results_rejected = 0;    // parsed but failed validation
  int64_t unknown_tasks = 0;       // results for tasks not in the batch
  int64_t duplicates = 0;          // results for tasks already done
  int64_t determinism_errors = 0;  // duplicates that differ
  int64_t tasks_sent = 0;
  int64_t results_accepted = 0;
  int64_t task_failures = 0;  // error replies + tasks lost with a worker
  int64_t workers_welcomed = 0;
  int64_t workers_refused = 0;
  int64_t workers_lost = 0;
};

class ZmqDispatcher : public Evaluator {
 public:
  explicit ZmqDispatcher(DispatcherOptions options);
  ~ZmqDispatcher() override;

  // Binds the ROUTER socket. False with *error when the endpoint is unusable.
  bool Start(std::string* error);
  // The bound endpoint with its real port (after Start).
  const std::string& endpoint() const { return endpoint_; }

  bool Evaluate(const std::vector<EvalTask>& tasks, const ResultSink& sink,
                std::string* error) override;

  // Serves hellos and heartbeats for `ms` without a batch (e.g. while waiting
  // for the first worker).
  void Idle(int ms);
  // Tells every worker the run is over.
  void SayGoodbye(const std::string& reason);

  int live_workers() const { return static_cast<int>(workers_.size()); }
  int live_threads() const;
  const DispatcherStats& stats() const { return stats_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Worker;
  struct Batch;

  void Turn(Batch* batch, int timeout_ms);
  void ReadAll(Batch* batch);
  void HandleFrame(const std::string& identity, const std::string& payload, Batch* batch);
  void HandleResult(Worker& worker, const pb::Result& result, Batch* batch);
  // Whether task `pos` is on its last attempt (a suspect); whether `w` holds
  // one; and the next queued task for `w` (taken off the queue), if any.
  bool Suspect(const Batch& batch, size_t pos) const;
  bool HoldsSuspect(const Worker& w, const Batch& batch) const;
  std::optional<size_t> NextTaskFor(const Worker& w, Batch* batch);
  // For a result from a peer that is not a worker: compares it with the
  // accepted or stored evaluation of its task. False when there is none.
  bool CompareOnly(const std::string& who, const pb::Result& result, const Batch* batch);
  // Compares a late result with the stored evaluation of its task (rejecting
  // one that fails the result checks against that evaluation's seeds). False
  // when nothing is stored for it.
  bool CompareStored(const std::string& who, const pb::Result& result);
  // Counts a duplicate, and a determinism error when it differs.
  void CountDuplicate(const std::string& who, const pb::Result& result, bool same,
                      const char* against);
  void HandleError(Worker& worker, const pb::Error& error, Batch* batch);
  void Dispatch(Batch* batch);
  void Heartbeats(Batch* batch);
  void ReapSilent(Batch* batch);
  void DropWorker(const std::string& identity, const std::string& why, bool count_failure,
                  Batch* batch);
  void Requeue(uint64_t task_id, bool count_failure, const std::string& why, Batch* batch);
  bool SendTo(const std::string& identity, pb::Envelope& envelope);

  DispatcherOptions options_;
  zmq::context_t ctx_;
  std::unique_ptr<zmq::socket_t> socket_;
  std::string endpoint_;
  std::map<std::string, std::unique_ptr<Worker>> workers_;  // by ZeroMQ identity
  std::vector<std::string> worker_order_;                   // welcome order, for dispatch
  Clock::time_point last_heartbeat_;
  DispatcherStats stats_;
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_DISPATCHER_H_
