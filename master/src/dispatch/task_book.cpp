#include "forage/master/dispatch/task_book.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "forage/proto/convert.h"
#include "forage/proto/protocol.h"
#include "task_text.h"

namespace forage::master {

namespace {

// Evaluation times the deadline's median is taken over.
constexpr size_t kTimingWindow = 63;
// Batches whose holders are remembered, for late results.
constexpr size_t kRememberedBatches = 2;

}  // namespace

std::string PeerHex(const std::string& identity) {
  static const char* digits = "0123456789abcdef";
  std::string hex;
  for (unsigned char c : identity) {
    hex += digits[c >> 4];
    hex += digits[c & 15];
  }
  return hex;
}

std::string SanitizeHost(const std::string& host) {
  constexpr size_t kMax = 64;
  std::string out;
  for (unsigned char c : host) {
    if (out.size() == kMax) {
      out += "...";
      break;
    }
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  return out;
}

bool ValidResult(const pb::Result& r, const EvalTask& task, const TaskBookOptions& options,
                 std::string* why) {
  const int robots = options.robots;
  if (r.trials_size() != static_cast<int>(task.seeds.size())) {
    *why = "has " + std::to_string(r.trials_size()) + " trials, task has " +
           std::to_string(task.seeds.size());
    return false;
  }
  for (int i = 0; i < r.trials_size(); ++i) {
    if (r.trials(i).seed() != task.seeds[static_cast<size_t>(i)]) {
      *why = "trial " + std::to_string(i) + " ran with seed " + std::to_string(r.trials(i).seed()) +
             ", the task's is " + std::to_string(task.seeds[static_cast<size_t>(i)]);
      return false;
    }
  }
  for (const pb::TrialMetrics& t : r.trials()) {
    if (t.deliveries() < 0 || t.pickups() < t.deliveries() || t.robot_count() != robots ||
        !std::isfinite(t.collision_seconds()) || !std::isfinite(t.travel_seconds()) ||
        !std::isfinite(t.search_seconds())) {
      *why = "has a trial with impossible metrics";
      return false;
    }
  }
  if (!std::isfinite(r.fitness())) {
    *why = "has a non-finite fitness";
    return false;
  }
  pb::TrialMetricsList list;
  *list.mutable_trials() = r.trials();
  const double fitness = MeanFitness(list, options.fitness_count);
  if (fitness != r.fitness()) {
    *why = "claims fitness " + std::to_string(r.fitness()) + " but its trials give " +
           std::to_string(fitness);
    return false;
  }
  return true;
}

TaskBook::TaskBook(TaskBookOptions options, StoredLookup stored)
    : options_(std::move(options)), stored_(std::move(stored)) {}

// ---- peers ----------------------------------------------------------------

Admission TaskBook::Hello(const std::string& identity, const std::string& host, int threads,
                          SteadyTime now) {
  Admission a;
  if (quarantined_.count(identity)) {
    ++stats_.workers_refused;
    a.kind = Admission::Kind::kRefuseQuarantined;
    a.reason =
        "this worker is quarantined for the rest of the run (its results were invalid, "
        "late or outvoted)";
    return a;
  }
  auto it = workers_.find(identity);
  const bool known = it != workers_.end();  // a repeated hello: welcomed again, not logged again
  if (!known) {
    if (static_cast<int>(workers_.size()) >= options_.max_workers) {
      ++stats_.workers_refused;
      a.kind = Admission::Kind::kRefuseFull;
      a.reason = "the master has its limit of " + std::to_string(options_.max_workers) + " workers";
      return a;
    }
    while (!recent_hellos_.empty() && now - recent_hellos_.front() >= std::chrono::seconds(1)) {
      recent_hellos_.pop_front();
    }
    if (static_cast<int>(recent_hellos_.size()) >= options_.max_hellos_per_second) {
      // Not answered: the peer says hello again after its liveness limit.
      a.kind = Admission::Kind::kIgnore;
      return a;
    }
    recent_hellos_.push_back(now);
    it = workers_.emplace(identity, Worker{}).first;
    order_.push_back(identity);
    ++stats_.workers_welcomed;
    it->second.last_progress = now;
  }
  Worker& w = it->second;
  w.name = SanitizeHost(host);
  if (w.name.empty()) w.name = "peer-" + std::to_string(order_.size());
  w.threads = std::clamp(threads, 1, 4096);
  w.capacity = std::clamp(2 * w.threads, 2, 256);
  w.last_seen = now;
  a.capacity = w.capacity;
  if (!known) {
    spdlog::info("worker {} joined ({} threads); {} worker(s)", w.name, w.threads, workers_.size());
  }
  return a;
}

bool TaskBook::Touch(const std::string& identity, SteadyTime now) {
  auto it = workers_.find(identity);
  if (it == workers_.end()) return false;
  it->second.last_seen = now;
  return true;
}

void TaskBook::Bye(const std::string& identity, const std::vector<uint64_t>& returned,
                   const std::string& reason, SteadyTime now) {
  auto it = workers_.find(identity);
  if (it == workers_.end()) return;
  for (uint64_t id : returned) {
    if (it->second.held.erase(id) == 0) continue;
    auto t = tasks_.find(id);
    if (t == tasks_.end()) continue;
    t->second.holders.erase(identity);
    if (WantsEvaluation(t->second)) Enqueue(id, /*front=*/true);
  }
  Drop(identity, "left: " + SanitizeHost(reason), now);
}

void TaskBook::Unreachable(const std::string& identity, SteadyTime now) {
  Drop(identity, "unreachable", now);
}

void TaskBook::Unsent(const std::string& identity, uint64_t task_id) {
  auto w = workers_.find(identity);
  auto t = tasks_.find(task_id);
  if (w == workers_.end() || t == tasks_.end() || !w->second.held.erase(task_id)) return;
  t->second.holders.erase(identity);
  t->second.ever_held.erase(identity);
  --stats_.tasks_sent;
  if (WantsEvaluation(t->second)) Enqueue(task_id, /*front=*/true);
}

void TaskBook::Tick(SteadyTime now) {
  std::vector<std::string> silent;
  for (const auto& [identity, w] : workers_) {
    if (now - w.last_seen > options_.liveness) silent.push_back(identity);
  }
  for (const std::string& identity : silent) {
    Drop(identity, "silent for " + std::to_string(options_.liveness.count()) + " ms", now);
  }
  // Overdue tasks: each one goes back to the queue, its holder takes a strike.
  struct Overdue {
    std::string identity;
    uint64_t id;
    std::chrono::milliseconds allowance;
  };
  std::vector<Overdue> overdue;
  const std::optional<double> median = MedianSeconds();
  for (auto& [identity, w] : workers_) {
    const auto allowance = Allowance(w, median);
    for (auto& [id, h] : w.held) {
      if (h.overdue) continue;
      if (now - std::max(h.since, w.last_progress) > allowance) {
        overdue.push_back({identity, id, allowance});
      }
    }
  }
  for (const auto& [identity, id, allowance] : overdue) {
    auto w = workers_.find(identity);
    if (w == workers_.end()) continue;  // quarantined by an earlier strike
    auto h = w->second.held.find(id);
    if (h == w->second.held.end()) continue;
    h->second.overdue = true;
    auto t = tasks_.find(id);
    if (t == tasks_.end() || !WantsEvaluation(t->second)) {
      continue;  // answered by someone else already: nothing was held up
    }
    ++stats_.deadlines_missed;
    t->second.holders.erase(identity);
    spdlog::warn("worker {} missed the deadline of {} ({} ms); sending it elsewhere",
                 w->second.name, TaskName(*t->second.task), allowance.count());
    Enqueue(id, /*front=*/true);
    Strike(identity, "missed a deadline", now);
  }
}

// ---- failures and peers ----------------------------------------------------

void TaskBook::Failure(Task& t, const std::string& identity, const std::string& why) {
  ++stats_.task_failures;
  t.failed_on.insert(identity);
  t.last_error = why;
  if (!WantsEvaluation(t)) return;
  if (Charged(t) >= options_.max_attempts) {
    Fail("task of " + TaskName(*t.task) + " failed " + std::to_string(Charged(t)) +
         " times (last: " + t.last_error + "); genome: " + GenomeText(t.task->genome));
    return;
  }
  Enqueue(proto::TaskId(t.task->generation, t.task->individual), /*front=*/true);
}

void TaskBook::Strike(const std::string& identity, const std::string& why, SteadyTime now) {
  (void)now;
  int& strikes = strikes_[identity];
  ++strikes;
  if (strikes >= options_.strikes_to_quarantine) {
    Quarantine(identity, why + " (" + std::to_string(strikes) + " strikes)");
  }
}

void TaskBook::Quarantine(const std::string& identity, const std::string& why) {
  if (!quarantined_.insert(identity).second) return;
  ++stats_.workers_quarantined;
  spdlog::error("worker {} is quarantined: {}; it gets no more tasks", Who(identity), why);
  auto it = workers_.find(identity);
  if (it == workers_.end()) return;
  for (const auto& [id, h] : it->second.held) {
    auto t = tasks_.find(id);
    if (t == tasks_.end()) continue;
    t->second.holders.erase(identity);
    if (WantsEvaluation(t->second)) Enqueue(id, /*front=*/true);
  }
  it->second.held.clear();
  quarantined_names_[identity] = it->second.name;
  workers_.erase(it);
  order_.erase(std::remove(order_.begin(), order_.end(), identity), order_.end());
}

void TaskBook::Drop(const std::string& identity, const std::string& why, SteadyTime now) {
  (void)now;
  auto it = workers_.find(identity);
  if (it == workers_.end()) return;
  Worker w = std::move(it->second);
  workers_.erase(it);
  order_.erase(std::remove(order_.begin(), order_.end(), identity), order_.end());
  ++stats_.workers_lost;
  departed_names_[identity] = w.name;
  spdlog::warn("worker {} {}; {} task(s) back in the queue; {} worker(s) left", w.name, why,
               w.held.size(), workers_.size());
  for (const auto& [id, h] : w.held) {
    auto t = tasks_.find(id);
    if (t == tasks_.end()) continue;
    t->second.holders.erase(identity);
    if (h.overdue) continue;  // already sent elsewhere
    Failure(t->second, identity, "worker " + w.name + " " + why);
    if (failed_) return;
  }
}

void TaskBook::Release(Task& t, uint64_t id, const std::string& identity) {
  t.holders.erase(identity);
  auto w = workers_.find(identity);
  if (w != workers_.end()) w->second.held.erase(id);
}

void TaskBook::Enqueue(uint64_t id, bool front) {
  auto it = tasks_.find(id);
  if (it == tasks_.end() || it->second.queued) return;
  it->second.queued = true;
  if (front) {
    queue_.push_front(id);
  } else {
    queue_.push_back(id);
  }
}

void TaskBook::Fail(std::string error) {
  if (failed_) return;  // the first cause is the one reported
  failed_ = true;
  error_ = std::move(error);
}

int TaskBook::Charged(const Task& t) const {
  int n = 0;
  for (const std::string& identity : t.failed_on) {
    n += proven_.count(identity) && !quarantined_.count(identity);
  }
  return n;
}

// A task on its last attempt is a suspect: it may be what kills workers. It
// is sent to a worker that holds nothing else, and that worker gets nothing
// more while it holds it, so that a task that crashes workers uses up its own
// attempts, not those of the tasks that happened to share a worker with it.
bool TaskBook::Suspect(const Task& t) const {
  const int charged = Charged(t);
  return charged > 0 && charged >= options_.max_attempts - 1;
}

bool TaskBook::MayTake(const std::string& identity, const Worker& w, const Task& t) const {
  // Not to a worker that holds it still, overdue or not.
  if (t.holders.count(identity) ||
      w.held.count(proto::TaskId(t.task->generation, t.task->individual))) {
    return false;
  }
  if (t.disputed && Voted(t, identity, w)) return false;
  if (t.failed_on.count(identity)) {
    // Only when no other live worker that could take it has not failed on it.
    const uint64_t id = proto::TaskId(t.task->generation, t.task->individual);
    for (const auto& [other, ow] : workers_) {
      if (other == identity || t.failed_on.count(other) || ow.held.count(id) ||
          (t.disputed && Voted(t, other, ow))) {
        continue;
      }
      return false;
    }
  }
  return true;
}

// Whether the worker made one of the task's results: by its identity, or by
// its name (a reconnected process has a new identity but the same name).
bool TaskBook::WantsEvaluation(const Task& t) { return !t.done || t.disputed; }

bool TaskBook::Voted(const Task& t, const std::string& identity, const Worker& w) const {
  for (const Vote& v : t.votes) {
    if (v.identity == identity || v.name == w.name) return true;
  }
  return false;
}

std::optional<double> TaskBook::MedianSeconds() const {
  if (recent_seconds_.empty()) return std::nullopt;
  std::vector<double> sorted(recent_seconds_.begin(), recent_seconds_.end());
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                   sorted.end());
  return sorted[sorted.size() / 2];
}

std::chrono::milliseconds TaskBook::Allowance(const Worker& w,
                                              std::optional<double> median_seconds) const {
  if (!median_seconds) return options_.first_deadline;
  const double median_per_trial = *median_seconds;
  // The tasks queued on the worker run `threads` at a time; each takes about
  // its trials times the median time of a trial.
  const double rounds =
      std::ceil(static_cast<double>(std::max<size_t>(w.held.size(), 1)) / w.threads);
  size_t trials = 1;
  for (const auto& [id, holding] : w.held) {
    const auto t = tasks_.find(id);
    if (t != tasks_.end() && t->second.task)
      trials = std::max(trials, t->second.task->seeds.size());
  }
  const double ms =
      static_cast<double>(options_.deadline_floor.count()) +
      options_.deadline_factor * median_per_trial * static_cast<double>(trials) * 1000.0 * rounds;
  return std::chrono::milliseconds(static_cast<int64_t>(std::min(ms, 1e12)));
}

void TaskBook::RecordSeconds(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) seconds = 0;
  recent_seconds_.push_back(std::min(seconds, 86400.0));
  if (recent_seconds_.size() > kTimingWindow) recent_seconds_.pop_front();
}

std::string TaskBook::Who(const std::string& identity) const {
  if (auto it = workers_.find(identity); it != workers_.end()) return it->second.name;
  if (auto it = departed_names_.find(identity); it != departed_names_.end()) return it->second;
  if (auto it = quarantined_names_.find(identity); it != quarantined_names_.end()) {
    return it->second;
  }
  return "peer " + PeerHex(identity);
}

void TaskBook::ErrorReply(const std::string& identity, uint64_t task_id, const std::string& message,
                          SteadyTime now) {
  Touch(identity, now);
  const std::string text = SanitizeHost(message.substr(0, 512));
  spdlog::warn("worker {} reports an error for task (generation {}, individual {}): {}",
               Who(identity), proto::TaskGeneration(task_id), proto::TaskIndividual(task_id), text);
  auto w = workers_.find(identity);
  auto it = tasks_.find(task_id);
  if (w == workers_.end() || it == tasks_.end() || !w->second.held.count(task_id)) return;
  // An overdue holding too: its task is elsewhere already, but the worker
  // must be free of it, or it could never take the task again.
  const bool overdue = w->second.held.at(task_id).overdue;
  Release(it->second, task_id, identity);
  if (overdue) return;
  std::set<std::string>& alike = it->second.error_peers[text];
  alike.insert(identity);
  if (stats_.results_accepted == 0 && static_cast<int>(alike.size()) >= options_.max_attempts) {
    Fail("task of " + TaskName(*it->second.task) + " failed with the same error on " +
         std::to_string(alike.size()) +
         " distinct workers, and no task of this run has succeeded yet: " + text +
         ". No worker can run this setting; nothing more is sent");
    return;
  }
  Failure(it->second, identity, text);
}

// ---- batches ---------------------------------------------------------------

void TaskBook::StartBatch(const std::vector<EvalTask>* tasks, const ResultSink* sink) {
  batch_ = tasks;
  sink_ = sink;
  batch_done_ = 0;
  failed_ = false;
  error_.clear();
  for (const EvalTask& task : *tasks) {
    const uint64_t id = proto::TaskId(task.generation, task.individual);
    Task& t = tasks_[id];
    t = Task{};
    t.task = &task;
    Enqueue(id, /*front=*/false);
  }
}

std::vector<Assignment> TaskBook::Assign(SteadyTime now) {
  std::vector<Assignment> out;
  if (failed_) return out;
  bool progress = true;
  while (progress && !queue_.empty()) {
    progress = false;
    for (const std::string& identity : order_) {
      if (queue_.empty()) break;
      Worker& w = workers_.at(identity);
      const int capacity = proven_.count(identity) ? w.capacity : 1;  // probation
      int active = 0;
      bool holds_suspect = false;
      for (const auto& [id, h] : w.held) {
        // An overdue task is another worker's now: a peer that keeps missing
        // deadlines keeps getting tasks until it is quarantined.
        if (h.overdue) continue;
        active += 1;
        auto t = tasks_.find(id);
        if (t != tasks_.end() && Suspect(t->second)) holds_suspect = true;
      }
      if (active >= capacity || holds_suspect) continue;
      for (auto q = queue_.begin(); q != queue_.end(); ++q) {
        Task& t = tasks_.at(*q);
        if (!MayTake(identity, w, t)) continue;
        if (Suspect(t) && active > 0) continue;
        const uint64_t id = *q;
        queue_.erase(q);
        t.queued = false;
        t.holders.insert(identity);
        t.ever_held.insert(identity);
        w.held[id] = Holding{now, false};
        ++stats_.tasks_sent;
        out.push_back({identity, t.task});
        progress = true;
        break;
      }
    }
  }
  return out;
}

bool TaskBook::Complete() const {
  return batch_ && batch_done_ == static_cast<int>(batch_->size()) && Settled();
}

bool TaskBook::Settled() const { return open_disputes_ == 0; }

void TaskBook::EndBatch() {
  std::map<uint64_t, std::set<std::string>> holders;
  for (auto it = tasks_.begin(); it != tasks_.end();) {
    if (it->second.own && it->second.disputed) {
      ++it;  // an open dispute about a stored evaluation: it goes on
      continue;
    }
    if (it->second.disputed) --open_disputes_;  // the batch failed or was interrupted
    holders[it->first] = std::move(it->second.ever_held);
    it = tasks_.erase(it);
  }
  past_holders_.push_back(std::move(holders));
  if (past_holders_.size() > kRememberedBatches) past_holders_.pop_front();
  std::deque<uint64_t> kept;
  for (uint64_t id : queue_) {
    if (tasks_.count(id)) kept.push_back(id);
  }
  queue_ = std::move(kept);
  // Tasks still queued on workers belong to this batch only: forget them.
  for (auto& [identity, w] : workers_) {
    for (auto h = w.held.begin(); h != w.held.end();) {
      h = tasks_.count(h->first) ? std::next(h) : w.held.erase(h);
    }
  }
  batch_ = nullptr;
  sink_ = nullptr;
}

std::string TaskBook::Stalled() const {
  if (queue_.empty() || workers_.empty()) return "";
  for (const auto& [identity, w] : workers_) {
    for (const auto& [id, h] : w.held) {
      if (!h.overdue) return "";  // someone is working
    }
  }
  for (uint64_t id : queue_) {
    const Task& t = tasks_.at(id);
    for (const auto& [identity, w] : workers_) {
      if (MayTake(identity, w, t)) return "";
    }
  }
  const Task& first = tasks_.at(queue_.front());
  return TaskName(*first.task) +
         (first.disputed ? " needs a third evaluation by a worker that has not evaluated it"
                         : " has no worker that may take it");
}

int TaskBook::live_workers() const { return static_cast<int>(workers_.size()); }

int TaskBook::live_threads() const {
  int n = 0;
  for (const auto& [identity, w] : workers_) n += w.threads;
  return n;
}

std::vector<std::string> TaskBook::worker_identities() const { return order_; }

std::string TaskBook::NameOf(const std::string& identity) const {
  auto it = workers_.find(identity);
  return it == workers_.end() ? std::string() : it->second.name;
}

}  // namespace forage::master
