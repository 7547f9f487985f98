// The dispatcher's policy, without a socket: which peer holds which task,
// which result is accepted, when a task is overdue, when a peer is
// quarantined and when a genome is to blame. The ZeroMQ shell
// (dispatcher.h) turns frames into calls and sends what Assign() returns;
// tests drive the book directly with a fake clock.
//
// The rules (proto/PROTOCOL.md has them for users):
// - A result counts only from a peer the task was sent to (now or before);
//   anything else is dropped and counted. It must pass the result checks.
// - A new peer is on probation: one task at a time until it returns a valid
//   result. Failures (error replies, invalid results, losses while holding a
//   task) are charged to a genome only on proven peers that are not
//   quarantined; a genome is named when it has failed on max_attempts
//   distinct such peers. A retry goes preferably to a peer it has not failed on.
//   Before any result of the run has been accepted, the same error reply
//   from max_attempts distinct peers, proven or not, fails the run: no peer
//   can be proven on a task that no worker can run.
// - Every held task has a deadline: floor + factor x the median evaluation
//   time x the batches of tasks queued ahead on the worker; progress (any
//   valid result) restarts the clock. Past it the task goes to another
//   worker too, and the holder takes a strike. Invalid results are strikes
//   too; strikes_to_quarantine strikes quarantine a peer: it is told so,
//   given nothing more, and its holdings go back to the queue uncharged.
// - Two different results for one task: a third peer, one that has not
//   evaluated it, decides. The outvoted peer is quarantined; an outvoted
//   accepted result is replaced (the sink sees it again with `replaces`);
//   an outvoted stored evaluation of an earlier generation, or three
//   different results, fail the run.
//
// Times are steady-clock points supplied by the caller. Not thread-safe.
#ifndef FORAGE_MASTER_DISPATCH_TASK_BOOK_H_
#define FORAGE_MASTER_DISPATCH_TASK_BOOK_H_

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "forage/master/dispatch/evaluator.h"

namespace forage::master {

using SteadyClock = std::chrono::steady_clock;
using SteadyTime = SteadyClock::time_point;

struct TaskBookOptions {
  int robots = 0;  // every trial of a valid result has this robot count
  // What a trial's fitness counts: a valid result's fitness is MeanFitness.
  sim::FitnessCount fitness_count = sim::FitnessCount::kDeliveries;
  int max_attempts = 3;  // distinct proven peers a task may fail on
  int strikes_to_quarantine = 3;
  int max_workers = 256;                     // welcomed peers at once; more hellos are refused
  int max_hellos_per_second = 50;            // new peers welcomed per second; more wait
  std::chrono::milliseconds liveness{3000};  // silence that makes a peer dead
  std::chrono::milliseconds deadline_floor{30000};  // the least time a task is given
  double deadline_factor = 5.0;                     // x the median evaluation time
  // A task's time before any evaluation has been timed in this run.
  std::chrono::milliseconds first_deadline{600000};
};

// A stored evaluation of an earlier generation, to check a late result with.
struct StoredEvaluation {
  pb::Genome genome;
  pb::TrialMetricsList trials;
  std::string worker;  // who computed it (by name)
};
using StoredLookup = std::function<std::optional<StoredEvaluation>(int generation, int individual)>;

struct DispatcherStats {
  int64_t frames_dropped = 0;      // did not parse, wrong version, bad shape (the shell's)
  int64_t results_rejected = 0;    // failed the result checks
  int64_t results_unassigned = 0;  // for a task never sent to that peer
  int64_t unknown_tasks = 0;       // for a task of no known generation
  int64_t duplicates = 0;          // further results of a task already done
  int64_t determinism_errors = 0;  // duplicates that differ
  int64_t disputes_resolved = 0;   // decided by a third evaluation
  int64_t tasks_sent = 0;
  int64_t results_accepted = 0;
  int64_t task_failures = 0;  // error replies, invalid results, tasks lost with a peer
  int64_t deadlines_missed = 0;
  int64_t workers_welcomed = 0;
  int64_t workers_refused = 0;  // by build, protocol, quarantine or the caps
  int64_t workers_lost = 0;
  int64_t workers_quarantined = 0;
};

// What a hello gets.
struct Admission {
  enum class Kind { kWelcome, kRefuseQuarantined, kRefuseFull, kIgnore };
  Kind kind = Kind::kWelcome;
  int capacity = 0;    // tasks the worker may hold (kWelcome)
  std::string reason;  // for the refusal or the log
};

// A task to send: the shell sends `task` to `identity`, or calls Unsent().
struct Assignment {
  std::string identity;
  const EvalTask* task = nullptr;  // owned by the book or the batch; valid until the next call
};

class TaskBook {
 public:
  TaskBook(TaskBookOptions options, StoredLookup stored);

  // Peers. `identity` is the transport's peer id; `host` as the peer says.
  Admission Hello(const std::string& identity, const std::string& host, int threads,
                  SteadyTime now);
  // Any other message from `identity`; false when it is not a welcomed worker.
  bool Touch(const std::string& identity, SteadyTime now);
  void Result(const std::string& identity, const pb::Result& result, SteadyTime now);
  void ErrorReply(const std::string& identity, uint64_t task_id, const std::string& message,
                  SteadyTime now);
  void Bye(const std::string& identity, const std::vector<uint64_t>& returned,
           const std::string& reason, SteadyTime now);
  // The shell could not reach the peer: it is gone.
  void Unreachable(const std::string& identity, SteadyTime now);
  // An assigned task could not be sent now (the peer's queue is full): it
  // goes back to the queue, charged to no one.
  void Unsent(const std::string& identity, uint64_t task_id);
  // Reaps silent peers and re-dispatches overdue tasks.
  void Tick(SteadyTime now);

  // One batch at a time; `tasks` and `sink` must outlive EndBatch().
  void StartBatch(const std::vector<EvalTask>* tasks, const ResultSink* sink);
  // Tasks to send now (each is taken as sent).
  std::vector<Assignment> Assign(SteadyTime now);
  // Every task of the batch accepted and no dispute open.
  [[nodiscard]] bool Complete() const;
  // No dispute open (about this batch or a stored evaluation).
  [[nodiscard]] bool Settled() const;
  bool failed() const { return failed_; }
  const std::string& error() const { return error_; }
  void EndBatch();

  // Work queued that no live, usable peer may take (e.g. a dispute that needs
  // a peer that has not evaluated the task): its description, else "".
  std::string Stalled() const;

  int live_workers() const;  // welcomed and not quarantined
  int live_threads() const;
  std::vector<std::string> worker_identities() const;
  std::string NameOf(const std::string& identity) const;  // sanitised; "" if unknown
  const DispatcherStats& stats() const { return stats_; }
  DispatcherStats& mutable_stats() { return stats_; }

 private:
  struct Holding {
    SteadyTime since;
    bool overdue = false;  // its deadline passed; someone else has it too
  };
  struct Worker {
    std::string name;
    int threads = 1;
    int capacity = 2;
    SteadyTime last_seen, last_progress;
    std::map<uint64_t, Holding> held;
  };
  struct Vote {
    std::string identity;  // "" for a stored evaluation
    std::string name;
    std::string trials;  // serialized pb::TrialMetricsList
  };
  struct Task {
    const EvalTask* task = nullptr;  // the batch's, or `own`'s
    std::optional<EvalTask> own;     // a dispute about a stored evaluation
    std::set<std::string> holders, ever_held, failed_on;
    // The peers that replied each error text (proven or not): the same error
    // from max_attempts distinct peers before anything was accepted is a
    // task nobody can run (a config no trial can start), not a bad peer.
    std::map<std::string, std::set<std::string>> error_peers;
    std::string last_error;
    bool done = false;
    bool queued = false;
    std::vector<Vote> votes;  // votes[0] is the accepted result
    bool disputed = false;
    bool decided = false;  // a dispute about it was decided: later dissent is outvoted
  };

  void Accept(Task& t, const std::string& identity, std::string trials, const pb::Result& r);
  void AddVote(Task& t, const std::string& identity, std::string trials, const pb::Result& r);
  void Decide(Task& t);
  void LateResult(const std::string& identity, const pb::Result& result);
  void Failure(Task& t, const std::string& identity, const std::string& why);
  void Strike(const std::string& identity, const std::string& why, SteadyTime now);
  void Quarantine(const std::string& identity, const std::string& why);
  void Drop(const std::string& identity, const std::string& why, SteadyTime now);
  void Release(Task& t, uint64_t id, const std::string& identity);
  void Enqueue(uint64_t id, bool front);
  void Fail(std::string error);
  int Charged(const Task& t) const;
  [[nodiscard]] bool Suspect(const Task& t) const;
  [[nodiscard]] bool MayTake(const std::string& identity, const Worker& w, const Task& t) const;
  [[nodiscard]] bool Voted(const Task& t, const std::string& identity, const Worker& w) const;
  // The median of the recent evaluation times per trial, s; none before the first.
  std::optional<double> MedianSeconds() const;
  std::chrono::milliseconds Allowance(const Worker& w, std::optional<double> median_seconds) const;
  // Not accepted yet, or accepted and disputed: someone should evaluate it.
  static bool WantsEvaluation(const Task& t);
  void RecordSeconds(double seconds);
  std::string Who(const std::string& identity) const;

  TaskBookOptions options_;
  StoredLookup stored_;
  std::map<std::string, Worker> workers_;  // by identity
  std::vector<std::string> order_;         // welcome order, for round-robin dispatch
  std::set<std::string> proven_, quarantined_;
  std::map<std::string, int> strikes_;
  // Names of peers no longer welcomed, for the messages about their late results.
  std::map<std::string, std::string> departed_names_, quarantined_names_;
  std::map<uint64_t, Task> tasks_;  // the batch's and open disputes
  std::deque<uint64_t> queue_;
  // Who held the tasks of the last two batches, for late results.
  std::deque<std::map<uint64_t, std::set<std::string>>> past_holders_;
  std::deque<double> recent_seconds_;     // evaluation times, newest last
  std::deque<SteadyTime> recent_hellos_;  // welcomes of new peers in the last second
  const std::vector<EvalTask>* batch_ = nullptr;
  const ResultSink* sink_ = nullptr;
  int batch_done_ = 0;     // tasks of the batch accepted
  int open_disputes_ = 0;  // tasks (of the batch or stored) awaiting a deciding evaluation
  bool failed_ = false;
  std::string error_;
  DispatcherStats stats_;
};

// A transport identity as hex, for messages about a peer with no name.
std::string PeerHex(const std::string& identity);

// A host name fit for a log line: printable ASCII, at most 64 characters.
std::string SanitizeHost(const std::string& host);

// Checks what a result claims against its task: one trial per seed, sane
// numbers (every trial with options.robots robots), and the fitness its
// trials give under options.fitness_count. False with *why.
[[nodiscard]] bool ValidResult(const pb::Result& result, const EvalTask& task,
                               const TaskBookOptions& options, std::string* why);

}  // namespace forage::master

#endif  // FORAGE_MASTER_DISPATCH_TASK_BOOK_H_
