// Peers played by the tests: hellos, a fake worker that collects tasks and
// answers them as the test says, and the master's summary counters.
#ifndef FORAGE_TESTS_MASTER_FAKE_PEER_H_
#define FORAGE_TESTS_MASTER_FAKE_PEER_H_

#include <catch2/catch.hpp>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "../common/zmq_util.h"
#include "evolution_runs.h"

namespace forage::testing {

inline pb::Envelope HelloEnvelope(const std::string& host) {
  pb::Envelope e;
  e.mutable_hello()->set_build_id(proto::BuildId());
  e.mutable_hello()->set_threads(1);
  e.mutable_hello()->set_host(host);
  return e;
}

// Says hello until the master answers, as a real worker does (it says hello
// again after 3 s of silence), for up to kShortTimeout; the answer or nullopt.
inline std::optional<pb::Envelope> SayHello(Dealer& peer, const pb::Envelope& hello) {
  std::optional<pb::Envelope> answer;
  for (int tries = 0; tries < 10 && !answer; ++tries) {
    peer.Send(hello);
    answer = peer.Receive(3s);
  }
  return answer;
}

// The number after `name` in the master's summary line ("frames dropped 7"); -1 if absent.
inline int StatOf(const std::string& log, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(log, m, std::regex(name + R"( (\d+))"))) return -1;
  return std::stoi(m[1]);
}

// A worker played by the test: says hello, collects the tasks it is given,
// and keeps itself alive with heartbeats until it goes silent.
class FakeWorker {
 public:
  // `threads` 1 takes at most 2 tasks at a time, 3 at most 6.
  FakeWorker(zmq::context_t& ctx, const std::string& endpoint, const std::string& name,
             int threads = 1)
      : peer_(ctx, endpoint) {
    pb::Envelope hello = HelloEnvelope(name);
    hello.mutable_hello()->set_threads(threads);
    const auto welcome = SayHello(peer_, hello);
    REQUIRE(welcome);
    REQUIRE(welcome->has_welcome());
  }
  // Reads what has arrived (for up to `wait`) and sends a heartbeat.
  void Pump(std::chrono::milliseconds wait = 50ms) {
    while (const auto e = peer_.Receive(wait)) {
      if (e->has_task()) tasks_.push_back(e->task());
      wait = 1ms;
    }
    pb::Envelope beat;
    beat.mutable_heartbeat();
    peer_.Send(beat);
  }
  // Waits for `n` tasks in all without sending anything (a stalled worker);
  // false if they do not come.
  bool CollectTasks(size_t n) {
    std::optional<pb::Envelope> e;
    while (tasks_.size() < n && (e = peer_.Receive(kShortTimeout))) {
      if (e->has_task()) tasks_.push_back(e->task());
    }
    return tasks_.size() >= n;
  }
  void Send(const pb::Envelope& e) { peer_.Send(e); }
  // A made-up result of `task` that passes the master's checks (one
  // delivery per trial).
  static pb::Envelope MadeUpResult(const pb::Task& task) {
    pb::Envelope e;
    pb::Result* r = e.mutable_result();
    r->set_task_id(task.task_id());
    r->set_generation(task.generation());
    r->set_individual(task.individual());
    for (uint64_t seed : task.trial_seeds()) {
      pb::TrialMetrics* m = r->add_trials();
      m->set_seed(seed);
      m->set_deliveries(1);
      m->set_pickups(1);
      m->set_robot_count(task.config().robots());
      m->set_length_seconds(task.config().length_seconds());
    }
    r->set_fitness(1.0);
    r->set_seconds(0.01);
    return e;
  }
  // Answers `task` with MadeUpResult: how a fake peer earns its way out of
  // probation.
  void Answer(const pb::Task& task) { peer_.Send(MadeUpResult(task)); }
  // The next Error the master sends (tasks and others are skipped); nullopt
  // if none comes.
  std::optional<pb::Error> NextError() {
    std::optional<pb::Envelope> e;
    while ((e = peer_.Receive(kShortTimeout)) && !e->has_error()) {
    }
    return e ? std::optional<pb::Error>(e->error()) : std::nullopt;
  }
  const std::vector<pb::Task>& tasks() const { return tasks_; }

 private:
  Dealer peer_;
  std::vector<pb::Task> tasks_;
};

// The stored evaluation of (generation, individual) as a Result message, or
// nullopt while it is not stored.
inline std::optional<pb::Envelope> StoredAsResult(const std::string& dir, int generation,
                                                  int individual) {
  const std::vector<EvaluationRow> rows = QueryRunDb(
      dir, [&](RunDb& db) { return db.Rows(generation); }, std::vector<EvaluationRow>{});
  for (const EvaluationRow& row : rows) {
    if (row.individual != individual) continue;
    pb::TrialMetricsList trials;
    REQUIRE(trials.ParseFromString(row.trials));
    pb::Envelope e;
    pb::Result* r = e.mutable_result();
    r->set_task_id(proto::TaskId(generation, individual));
    r->set_generation(generation);
    r->set_individual(individual);
    *r->mutable_trials() = trials.trials();
    r->set_fitness(row.fitness);
    r->set_seconds(1.0);
    return e;
  }
  return std::nullopt;
}

}  // namespace forage::testing

#endif  // FORAGE_TESTS_MASTER_FAKE_PEER_H_
