// The task book's results (task_book.h): accepting one, the votes of a
// dispute and their decision, and results that arrive after their batch.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "forage/master/dispatch/task_book.h"
#include "forage/proto/convert.h"
#include "forage/proto/protocol.h"
#include "task_text.h"

namespace forage::master {

void TaskBook::Result(const std::string& identity, const pb::Result& result, SteadyTime now) {
  Touch(identity, now);
  const uint64_t id = result.task_id();
  if (id != proto::TaskId(result.generation(), result.individual())) {
    ++stats_.results_rejected;
    spdlog::warn("rejected a result from {}: task id does not match its generation/individual",
                 Who(identity));
    return;
  }
  if (quarantined_.count(identity)) {
    ++stats_.results_unassigned;
    return;
  }
  auto it = tasks_.find(id);
  if (it == tasks_.end()) {
    LateResult(identity, result);
    return;
  }
  Task& t = it->second;
  if (!t.ever_held.count(identity)) {
    ++stats_.results_unassigned;
    spdlog::warn("dropped a result from {} for {}: the task was never sent to it", Who(identity),
                 TaskName(*t.task));
    return;
  }
  std::string why;
  if (!ValidResult(result, *t.task, options_, &why)) {
    ++stats_.results_rejected;
    spdlog::warn("rejected a result from {} ({}): {}", Who(identity), TaskName(*t.task), why);
    const bool held = t.holders.count(identity) > 0;
    Release(t, id, identity);
    // The strike first: a peer it quarantines is not charged to the genome.
    Strike(identity, "sent an invalid result", now);
    if (held) Failure(t, identity, "invalid result: " + why);
    return;
  }
  const bool held = t.holders.count(identity) > 0;
  Release(t, id, identity);
  auto w = workers_.find(identity);
  if (w != workers_.end()) {
    w->second.last_progress = now;
    if (!proven_.count(identity)) proven_.insert(identity);
  }
  // Per trial: validation tasks run more trials than the generations' tasks.
  if (held || !t.done) {
    RecordSeconds(result.seconds() /
                  static_cast<double>(std::max<size_t>(t.task->seeds.size(), 1)));
  }
  std::string trials = TrialBytes(result);
  if (!t.done) {
    Accept(t, identity, std::move(trials), result);
  } else {
    AddVote(t, identity, std::move(trials), result);
  }
}

void TaskBook::Accept(Task& t, const std::string& identity, std::string trials,
                      const pb::Result& r) {
  t.done = true;
  ++batch_done_;
  t.votes.push_back({identity, Who(identity), trials});
  // Nobody else needs to compute it now (holders keep it until they answer).
  queue_.erase(std::remove(queue_.begin(), queue_.end(),
                           proto::TaskId(t.task->generation, t.task->individual)),
               queue_.end());
  t.queued = false;
  ++stats_.results_accepted;
  EvalResult out;
  out.generation = t.task->generation;
  out.individual = t.task->individual;
  out.trials.ParseFromString(trials);
  out.fitness = MeanFitness(out.trials, options_.fitness_count);
  out.worker = Who(identity);
  out.seconds = r.seconds();
  std::string sink_error;
  if (sink_ && !(*sink_)(out, &sink_error)) Fail(sink_error);
}

void TaskBook::AddVote(Task& t, const std::string& identity, std::string trials,
                       const pb::Result& r) {
  (void)r;
  ++stats_.duplicates;
  for (const Vote& v : t.votes) {
    if (v.identity == identity) return;  // it said so before
  }
  const bool agrees = trials == t.votes[0].trials;
  t.votes.push_back({identity, Who(identity), std::move(trials)});
  if (!agrees && t.decided) {
    // Decided already by two agreeing results: this one is simply outvoted.
    ++stats_.determinism_errors;
    Quarantine(identity, "outvoted on " + TaskName(*t.task));
    return;
  }
  if (!agrees) {
    ++stats_.determinism_errors;
    spdlog::error(
        "DETERMINISM ERROR: worker {} returned different trials for {} than {}; a third "
        "evaluation decides",
        Who(identity), TaskName(*t.task), t.votes[0].name);
    if (!t.disputed) ++open_disputes_;
    t.disputed = true;
  }
  if (t.disputed) Decide(t);
}

void TaskBook::Decide(Task& t) {
  const uint64_t id = proto::TaskId(t.task->generation, t.task->individual);
  // Votes of quarantined peers do not count.
  const auto counts = [this](const Vote& v) {
    return v.identity.empty() || !quarantined_.count(v.identity);
  };
  const Vote* winner = nullptr;
  for (const Vote& a : t.votes) {
    if (!counts(a)) continue;
    int n = 0;
    for (const Vote& b : t.votes) n += counts(b) && a.trials == b.trials;
    if (n < 2) continue;
    if (winner && winner->trials != a.trials) {
      Fail("unresolved determinism error: " + TaskName(*t.task) +
           " has two different results with two votes each; genome: " + GenomeText(t.task->genome));
      return;
    }
    winner = &a;
  }
  if (!winner) {
    if (t.votes.size() >= 3) {
      std::string who;
      for (const Vote& v : t.votes) who += (who.empty() ? "" : ", ") + v.name;
      Fail("unresolved determinism error: " + TaskName(*t.task) + " gave " +
           std::to_string(t.votes.size()) + " different results (" + who +
           "); genome: " + GenomeText(t.task->genome));
      return;
    }
    if (!t.queued) Enqueue(id, /*front=*/true);
    return;
  }
  t.disputed = false;
  t.decided = true;
  --open_disputes_;
  ++stats_.disputes_resolved;
  if (t.queued) {  // a third evaluation still waiting is not needed now
    queue_.erase(std::remove(queue_.begin(), queue_.end(), id), queue_.end());
    t.queued = false;
  }
  const std::string winning = winner->trials;
  const bool accepted_stands = winning == t.votes[0].trials;
  for (const Vote& v : t.votes) {
    if (v.trials != winning && !v.identity.empty()) {
      Quarantine(v.identity, "outvoted on " + TaskName(*t.task));
    }
  }
  if (accepted_stands) {
    spdlog::warn("{}: the third evaluation agrees with the accepted result", TaskName(*t.task));
    return;
  }
  if (t.own) {
    Fail("the stored evaluation of " + TaskName(*t.task) + " (by " + t.votes[0].name +
         ") was outvoted by two later evaluations; every generation from " +
         std::to_string(t.task->generation) +
         " on may be wrong: start the run again with trusted workers");
    return;
  }
  spdlog::warn("{}: the accepted result (by {}) was outvoted and is replaced", TaskName(*t.task),
               t.votes[0].name);
  std::string winner_name;
  for (const Vote& v : t.votes) {
    if (v.trials == winning) winner_name = v.name;
  }
  std::rotate(t.votes.begin(),
              std::find_if(t.votes.begin(), t.votes.end(),
                           [&](const Vote& v) { return v.trials == winning; }),
              t.votes.end());
  EvalResult out;
  out.generation = t.task->generation;
  out.individual = t.task->individual;
  out.trials.ParseFromString(winning);
  out.fitness = MeanFitness(out.trials, options_.fitness_count);
  out.worker = winner_name;
  out.replaces = true;
  std::string sink_error;
  if (sink_ && !(*sink_)(out, &sink_error)) Fail(sink_error);
}

void TaskBook::LateResult(const std::string& identity, const pb::Result& result) {
  const uint64_t id = result.task_id();
  bool held = false;
  for (const auto& batch : past_holders_) {
    auto it = batch.find(id);
    if (it != batch.end() && it->second.count(identity)) held = true;
  }
  if (!held) {
    ++stats_.unknown_tasks;
    spdlog::warn("dropped a result from {} for unknown task (generation {}, individual {})",
                 Who(identity), result.generation(), result.individual());
    return;
  }
  std::optional<StoredEvaluation> stored =
      stored_ ? stored_(result.generation(), result.individual()) : std::nullopt;
  if (!stored) {
    ++stats_.unknown_tasks;
    return;
  }
  EvalTask task;
  task.generation = result.generation();
  task.individual = result.individual();
  task.genome = stored->genome;
  for (const pb::TrialMetrics& m : stored->trials.trials()) task.seeds.push_back(m.seed());
  std::string why;
  if (!ValidResult(result, task, options_, &why)) {
    ++stats_.results_rejected;
    spdlog::warn("rejected a late result from {} ({}): {}", Who(identity), TaskName(task), why);
    return;
  }
  // A dispute about a stored evaluation lives in the book until it is decided.
  Task& t = tasks_[id];
  t.own = std::move(task);
  t.task = &*t.own;
  t.done = true;
  for (const auto& batch : past_holders_) {
    if (auto it = batch.find(id); it != batch.end())
      t.ever_held.insert(it->second.begin(), it->second.end());
  }
  t.votes.push_back({"", stored->worker, stored->trials.SerializeAsString()});
  AddVote(t, identity, TrialBytes(result), result);
  if (!t.disputed && !failed_) tasks_.erase(id);
}

}  // namespace forage::master
