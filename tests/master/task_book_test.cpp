// The dispatcher's policy, driven without sockets on a fake clock: who may
// answer a task, deadlines, probation, quarantine, votes and caps.
#include "forage/master/dispatch/task_book.h"

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "forage/proto/protocol.h"

namespace forage::master {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr int kRobots = 4;

std::vector<EvalTask> MakeTasks(int generation, int n) {
  std::vector<EvalTask> tasks;
  for (int i = 0; i < n; ++i) {
    EvalTask t;
    t.generation = generation;
    t.individual = i;
    t.genome.set_pss(0.1 + 0.01 * i);
    t.seeds = {1000u + static_cast<uint64_t>(i), 2000u + static_cast<uint64_t>(i)};
    tasks.push_back(t);
  }
  return tasks;
}

// A result for `task` that passes the checks, `deliveries` in every trial.
pb::Result Answer(const EvalTask& task, int deliveries, double wall_seconds = 1.0) {
  pb::Result r;
  r.set_task_id(proto::TaskId(task.generation, task.individual));
  r.set_generation(task.generation);
  r.set_individual(task.individual);
  for (uint64_t seed : task.seeds) {
    pb::TrialMetrics* m = r.add_trials();
    m->set_seed(seed);
    m->set_deliveries(deliveries);
    m->set_pickups(deliveries);
    m->set_robot_count(kRobots);
  }
  r.set_fitness(deliveries);
  r.set_seconds(wall_seconds);
  return r;
}

// A book with a fake clock and a sink that records what it is given.
struct Fixture {
  explicit Fixture(TaskBookOptions o = Defaults())
      : book(o, [this](int g, int i) { return Stored(g, i); }) {}

  static TaskBookOptions Defaults() {
    TaskBookOptions o;
    o.robots = kRobots;
    o.deadline_floor = milliseconds(1000);
    o.first_deadline = seconds(20);
    return o;
  }

  std::optional<StoredEvaluation> Stored(int generation, int individual) {
    auto it = stored.find({generation, individual});
    if (it == stored.end()) return std::nullopt;
    return it->second;
  }

  void Start(const std::vector<EvalTask>& batch) {
    tasks = batch;
    book.StartBatch(&tasks, &sink);
  }
  // Ends the batch and stores its results, as the evolution does.
  void End() {
    for (const EvalResult& r : results) {
      StoredEvaluation e;
      e.genome = tasks[static_cast<size_t>(r.individual)].genome;
      e.trials = r.trials;
      e.worker = r.worker;
      stored[{r.generation, r.individual}] = e;
    }
    book.EndBatch();
  }
  void Join(const std::string& id, int threads = 1) {
    REQUIRE(book.Hello(id, id, threads, now).kind == Admission::Kind::kWelcome);
  }
  // Assignments made now, as (identity, individual).
  std::vector<std::pair<std::string, int>> Assign() {
    std::vector<std::pair<std::string, int>> out;
    for (const Assignment& a : book.Assign(now)) out.emplace_back(a.identity, a.task->individual);
    return out;
  }
  // The clock moves on by `dt` in steps of at most 500 ms, the book ticking
  // after each, with heartbeats from everyone in `alive` before each step.
  void Advance(milliseconds dt, const std::vector<std::string>& alive) {
    while (dt.count() > 0) {
      const milliseconds step = std::min(dt, milliseconds(500));
      for (const std::string& id : alive) book.Touch(id, now);
      now += step;
      dt -= step;
      book.Tick(now);
    }
  }
  int Individuals(const std::string& id, const std::vector<std::pair<std::string, int>>& a) {
    int n = 0;
    for (const auto& [who, ind] : a) n += who == id;
    return n;
  }

  SteadyTime now{};
  std::vector<EvalTask> tasks;
  std::vector<EvalResult> results;
  std::map<std::pair<int, int>, StoredEvaluation> stored;
  ResultSink sink = [this](const EvalResult& r, std::string*) {
    if (r.replaces) {
      for (EvalResult& old : results) {
        if (old.individual == r.individual) old = r;
      }
    } else {
      results.push_back(r);
    }
    return true;
  };
  TaskBook book;
};

// a is given task 0 of a one-task batch, misses its deadline, b is given it
// too; a answers `a_says` deliveries (accepted), b `b_says`: a dispute when
// they differ.
void DisputeBetweenAAndB(Fixture& f, int a_says, int b_says) {
  f.Start(MakeTasks(0, 1));
  f.Join("a");
  f.Join("b");
  REQUIRE(f.Assign() == std::vector<std::pair<std::string, int>>{{"a", 0}});
  f.Advance(seconds(21), {"a", "b"});
  REQUIRE(f.Assign() == std::vector<std::pair<std::string, int>>{{"b", 0}});
  f.book.Result("a", Answer(f.tasks[0], a_says), f.now);
  f.book.Result("b", Answer(f.tasks[0], b_says), f.now);
}

TEST_CASE("a new peer is on probation: one task until it returns a valid result",
          "[master][book]") {
  Fixture f;
  f.Start(MakeTasks(0, 6));
  f.Join("a", /*threads=*/2);
  auto sent = f.Assign();
  REQUIRE(sent.size() == 1);
  f.book.Result("a", Answer(f.tasks[0], 3), f.now);
  REQUIRE(f.results.size() == 1);
  // Proven: now up to 2 x threads at a time.
  sent = f.Assign();
  CHECK(sent.size() == 4);
}

TEST_CASE("a result's fitness must be the mean of the count the run scores", "[master][book]") {
  const EvalTask task = MakeTasks(0, 1)[0];
  // 3 deliveries and 5 pickups in every trial.
  pb::Result r = Answer(task, 3);
  for (pb::TrialMetrics& m : *r.mutable_trials()) m.set_pickups(5);
  TaskBookOptions by_deliveries = Fixture::Defaults();
  TaskBookOptions by_pickups = Fixture::Defaults();
  by_pickups.fitness_count = sim::FitnessCount::kPickups;
  std::string why;
  CHECK(ValidResult(r, task, by_deliveries, &why));
  CHECK_FALSE(ValidResult(r, task, by_pickups, &why));
  CHECK(why.find("claims fitness") != std::string::npos);
  r.set_fitness(5);
  CHECK(ValidResult(r, task, by_pickups, &why));
  CHECK_FALSE(ValidResult(r, task, by_deliveries, &why));

  // The book hands the sink the fitness of that count.
  Fixture f(by_pickups);
  f.Start({task});
  f.Join("a");
  REQUIRE(f.Assign().size() == 1);
  f.book.Result("a", r, f.now);
  REQUIRE(f.results.size() == 1);
  CHECK(f.results[0].fitness == 5.0);
}

TEST_CASE("a result counts only from a peer the task was sent to", "[master][book]") {
  Fixture f;
  f.Start(MakeTasks(0, 2));
  f.Join("a");
  f.Join("b");
  const auto sent = f.Assign();
  REQUIRE(sent.size() == 2);
  const std::string holder_of_0 = sent[0].second == 0 ? sent[0].first : sent[1].first;
  const std::string other = holder_of_0 == "a" ? "b" : "a";
  // A welcomed peer answering a task it was not given, and a stranger.
  f.book.Result(other, Answer(f.tasks[0], 9), f.now);
  f.book.Result("stranger", Answer(f.tasks[0], 9), f.now);
  CHECK(f.results.empty());
  CHECK(f.book.stats().results_unassigned == 2);
  f.book.Result(holder_of_0, Answer(f.tasks[0], 3), f.now);
  REQUIRE(f.results.size() == 1);
  CHECK(f.results[0].fitness == 3.0);
}

TEST_CASE("a task past its deadline goes to another worker, and the late answer still counts",
          "[master][book]") {
  Fixture f;
  f.Start(MakeTasks(0, 2));
  f.Join("slow");
  f.Join("fast");
  auto sent = f.Assign();
  REQUIRE(sent.size() == 2);
  const int slow_task = sent[0].first == "slow" ? sent[0].second : sent[1].second;
  const int fast_task = 1 - slow_task;
  f.book.Result("fast", Answer(f.tasks[static_cast<size_t>(fast_task)], 2, /*seconds=*/1.0), f.now);
  // Deadline: 1 s floor + 5 x the 1 s median for one task queued: 6 s.
  f.Advance(milliseconds(5900), {"slow", "fast"});
  CHECK(f.Assign().empty());
  f.Advance(milliseconds(200), {"slow", "fast"});
  CHECK(f.book.stats().deadlines_missed == 1);
  sent = f.Assign();
  REQUIRE(sent.size() == 1);
  CHECK(sent[0] == std::make_pair(std::string("fast"), slow_task));
  // The slow worker answers first after all: accepted; fast's answer is a duplicate.
  f.book.Result("slow", Answer(f.tasks[static_cast<size_t>(slow_task)], 4), f.now);
  f.book.Result("fast", Answer(f.tasks[static_cast<size_t>(slow_task)], 4), f.now);
  CHECK(f.book.Complete());
  CHECK(f.book.stats().duplicates == 1);
  CHECK(f.book.stats().determinism_errors == 0);
}

TEST_CASE("a peer that heartbeats but never answers is quarantined, uncharged to the genomes",
          "[master][book]") {
  Fixture f;
  f.Start(MakeTasks(0, 4));
  f.Join("mute");
  REQUIRE(f.Assign().size() == 1);  // probation: one task
  for (int k = 0; k < 3; ++k) {
    f.Advance(seconds(21), {"mute"});  // past the first deadline (nothing timed yet)
    f.Assign();
  }
  CHECK(f.book.stats().deadlines_missed == 3);
  CHECK(f.book.stats().workers_quarantined == 1);
  CHECK_FALSE(f.book.failed());
  CHECK(f.book.live_workers() == 0);
  // It may not come back; an honest worker does everything.
  CHECK(f.book.Hello("mute", "mute", 1, f.now).kind == Admission::Kind::kRefuseQuarantined);
  f.Join("honest", 4);
  for (int round = 0; round < 10 && !f.book.Complete(); ++round) {
    for (const auto& [who, ind] : f.Assign()) {
      f.book.Result(who, Answer(f.tasks[static_cast<size_t>(ind)], 1), f.now);
    }
  }
  CHECK(f.book.Complete());
}

TEST_CASE("three invalid results quarantine the peer, not the genome", "[master][book]") {
  TaskBookOptions o = Fixture::Defaults();
  o.max_attempts = 2;
  Fixture f(o);
  f.Start(MakeTasks(0, 1));
  f.Join("liar");
  for (int k = 0; k < 3; ++k) {
    const auto sent = f.Assign();
    REQUIRE(sent.size() == 1);  // the only worker may retry what failed on it
    pb::Result bad = Answer(f.tasks[0], 2);
    bad.set_fitness(7);  // not what its trials give
    f.book.Result("liar", bad, f.now);
  }
  CHECK(f.book.stats().results_rejected == 3);
  CHECK(f.book.stats().workers_quarantined == 1);
  CHECK_FALSE(f.book.failed());
  f.Join("honest");
  const auto sent = f.Assign();
  REQUIRE(sent.size() == 1);
  f.book.Result("honest", Answer(f.tasks[0], 2), f.now);
  CHECK(f.book.Complete());
}

TEST_CASE("a genome is named once it fails on max_attempts distinct proven workers",
          "[master][book]") {
  Fixture f;  // max_attempts 3
  f.Start(MakeTasks(0, 3));
  // Peers that die holding tasks before they have answered anything are not
  // charged to those tasks' genomes (a flood of idle peers names no genome).
  for (const char* idle : {"idle1", "idle2", "idle3", "idle4"}) {
    f.Join(idle);
    f.Assign();
    f.book.Unreachable(idle, f.now);
  }
  CHECK(f.book.stats().task_failures == 4);  // each retry of a task to the next idle peer
  CHECK_FALSE(f.book.failed());
  for (const char* w : {"p1", "p2", "p3"}) f.Join(w);
  for (const auto& [who, ind] : f.Assign()) {
    f.book.Result(who, Answer(f.tasks[static_cast<size_t>(ind)], 1), f.now);
  }
  REQUIRE(f.book.Complete());
  f.End();
  // A task that kills every proven worker it is sent to.
  f.Start(MakeTasks(1, 1));
  for (const char* w : {"p1", "p2", "p3"}) {
    REQUIRE_FALSE(f.book.failed());
    REQUIRE(f.Assign() == std::vector<std::pair<std::string, int>>{{w, 0}});
    f.book.Unreachable(w, f.now);
  }
  REQUIRE(f.book.failed());
  CHECK(f.book.error().find("task of generation 1, individual 0 failed 3 times (last: worker p3 "
                            "unreachable)") != std::string::npos);
  CHECK(f.book.error().find("genome: pss=") != std::string::npos);
}

uint64_t TaskIdOf(const EvalTask& task) { return proto::TaskId(task.generation, task.individual); }

TEST_CASE("the same error from max_attempts distinct peers before any success stops the run",
          "[master][book]") {
  SECTION("a task no worker can run") {
    Fixture f;  // max_attempts 3
    f.Start(MakeTasks(0, 2));
    for (const char* w : {"w1", "w2", "w3"}) f.Join(w);
    for (int round = 0; round < 3 && !f.book.failed(); ++round) {
      for (const auto& [who, ind] : f.Assign()) {
        f.book.ErrorReply(who, TaskIdOf(f.tasks[static_cast<size_t>(ind)]),
                          "a cluster of side 4 does not fit inside the forage range", f.now);
      }
    }
    REQUIRE(f.book.failed());
    CHECK(f.book.error().find("failed with the same error on 3 distinct workers, and no task of "
                              "this run has succeeded yet: a cluster of side 4") !=
          std::string::npos);
    CHECK(f.Assign().empty());  // nothing more is sent
  }
  SECTION("errors that differ, or come after a success, are the peers' own") {
    Fixture f;
    f.Start(MakeTasks(0, 2));
    for (const char* w : {"w1", "w2", "w3"}) f.Join(w);
    int n = 0;
    for (const auto& [who, ind] : f.Assign()) {
      if (ind == 0) {
        f.book.Result(who, Answer(f.tasks[0], 1), f.now);
      } else {
        f.book.ErrorReply(who, TaskIdOf(f.tasks[1]), "out of memory " + std::to_string(n++), f.now);
      }
    }
    for (int round = 0; round < 4; ++round) {
      for (const auto& [who, ind] : f.Assign()) {
        f.book.ErrorReply(who, TaskIdOf(f.tasks[static_cast<size_t>(ind)]), "same", f.now);
      }
    }
    CHECK_FALSE(f.book.failed());
  }
}

TEST_CASE("a disputed result is decided by a third worker, and the outvoted one is quarantined",
          "[master][book]") {
  const bool accepted_wins = GENERATE(true, false);
  INFO((accepted_wins ? "the third agrees with the accepted result" : "it agrees with the second"));
  Fixture f;
  DisputeBetweenAAndB(f, 5, 6);
  CHECK(f.book.stats().determinism_errors == 1);
  CHECK_FALSE(f.book.Complete());
  // Neither a nor b may decide; c may.
  CHECK(f.Assign().empty());
  CHECK_FALSE(f.book.Stalled().empty());
  f.Join("c");
  REQUIRE(f.Assign() == std::vector<std::pair<std::string, int>>{{"c", 0}});
  f.book.Result("c", Answer(f.tasks[0], accepted_wins ? 5 : 6), f.now);
  CHECK(f.book.Complete());
  CHECK(f.book.stats().disputes_resolved == 1);
  CHECK(f.book.stats().workers_quarantined == 1);
  REQUIRE(f.results.size() == 1);
  CHECK(f.results[0].fitness == (accepted_wins ? 5.0 : 6.0));
  CHECK(f.book.Hello(accepted_wins ? "b" : "a", "x", 1, f.now).kind ==
        Admission::Kind::kRefuseQuarantined);
}

TEST_CASE("three different results of one task stop the run", "[master][book]") {
  Fixture f;
  DisputeBetweenAAndB(f, 5, 6);
  f.Join("c");
  f.Assign();
  f.book.Result("c", Answer(f.tasks[0], 7), f.now);
  REQUIRE(f.book.failed());
  CHECK(f.book.error().find("unresolved determinism error") != std::string::npos);
}

TEST_CASE("a late result that disagrees with a stored evaluation is decided in a later batch",
          "[master][book]") {
  Fixture f;
  f.Start(MakeTasks(0, 1));
  f.Join("a");
  f.Join("b");
  f.Assign();  // to a
  f.Advance(seconds(21), {"a", "b"});
  f.Assign();  // to b too
  f.book.Result("b", Answer(f.tasks[0], 5), f.now);
  REQUIRE(f.book.Complete());
  f.End();
  // a answers generation 0 after it was stored, differently.
  f.book.Result("a", Answer(f.tasks[0], 8), f.now);
  CHECK(f.book.stats().determinism_errors == 1);
  CHECK_FALSE(f.book.Settled());
  // The next batch carries the vote: not to b (it made the stored one), not to a.
  f.Join("c");
  f.Start(MakeTasks(1, 1));
  const auto sent = f.Assign();
  CHECK(f.Individuals("c", sent) >= 1);
  for (const auto& [who, ind] : sent) {
    if (who == "c") f.book.Result("c", Answer(MakeTasks(0, 1)[0], 5), f.now);
  }
  CHECK(f.book.Settled());
  CHECK(f.book.stats().workers_quarantined == 1);
  CHECK_FALSE(f.book.failed());
}

TEST_CASE("an error reply after a missed deadline leaves the task takable, not stuck",
          "[master][book]") {
  Fixture f;
  f.Start(MakeTasks(0, 1));
  f.Join("a");
  f.Join("b");
  REQUIRE(f.Assign() == std::vector<std::pair<std::string, int>>{{"a", 0}});
  f.Advance(seconds(21), {"a", "b"});  // a is overdue; b gets it too
  REQUIRE(f.Assign() == std::vector<std::pair<std::string, int>>{{"b", 0}});
  f.book.ErrorReply("b", proto::TaskId(0, 0), "trial failed", f.now);
  // a still holds it (overdue) and b failed on it: b is the one that may retry.
  CHECK(f.Assign() == std::vector<std::pair<std::string, int>>{{"b", 0}});
  f.book.Result("b", Answer(f.tasks[0], 2), f.now);
  CHECK(f.book.Complete());
}

TEST_CASE("dissent after a dispute is decided is outvoted and does not reverse the decision",
          "[master][book]") {
  Fixture f;
  f.Start(MakeTasks(0, 1));
  for (const char* w : {"a", "b", "d"}) f.Join(w);
  REQUIRE(f.Assign().size() == 1);  // a
  f.Advance(seconds(21), {"a", "b", "d"});
  REQUIRE(f.Assign().size() == 1);  // b
  f.Advance(seconds(21), {"a", "b", "d"});
  REQUIRE(f.Assign().size() == 1);  // d
  f.book.Result("a", Answer(f.tasks[0], 5), f.now);
  f.book.Result("b", Answer(f.tasks[0], 6), f.now);
  f.Join("c");
  REQUIRE(f.Assign() == std::vector<std::pair<std::string, int>>{{"c", 0}});
  f.book.Result("c", Answer(f.tasks[0], 5), f.now);  // decided: 5, b quarantined
  f.book.Result("d", Answer(f.tasks[0], 6), f.now);  // a second 6 comes too late
  CHECK_FALSE(f.book.failed());
  CHECK(f.book.Complete());
  CHECK(f.book.stats().workers_quarantined == 2);
  REQUIRE(f.results.size() == 1);
  CHECK(f.results[0].fitness == 5.0);
}

TEST_CASE("the invalid result that quarantines a peer is not charged to the genome",
          "[master][book]") {
  TaskBookOptions o = Fixture::Defaults();
  o.max_attempts = 1;
  o.strikes_to_quarantine = 1;
  Fixture f(o);
  f.Start(MakeTasks(0, 2));
  f.Join("p");
  REQUIRE(f.Assign().size() == 1);
  f.book.Result("p", Answer(f.tasks[0], 1), f.now);  // proven
  REQUIRE(f.Assign() == std::vector<std::pair<std::string, int>>{{"p", 1}});
  pb::Result bad = Answer(f.tasks[1], 1);
  bad.set_fitness(9);
  f.book.Result("p", bad, f.now);
  CHECK(f.book.stats().workers_quarantined == 1);
  CHECK_FALSE(f.book.failed());
}

TEST_CASE("a worker that reconnects under a new identity may not decide its own dispute",
          "[master][book]") {
  Fixture f;
  DisputeBetweenAAndB(f, 5, 6);
  // "a" again, with a new transport identity but the same name.
  REQUIRE(f.book.Hello("a-again", "a", 1, f.now).kind == Admission::Kind::kWelcome);
  CHECK(f.Assign().empty());
  CHECK(f.book.Stalled().find("needs a third evaluation") != std::string::npos);
}

TEST_CASE("hellos beyond the worker cap are refused, beyond the hello rate ignored",
          "[master][book]") {
  TaskBookOptions o = Fixture::Defaults();
  o.max_workers = 3;
  o.max_hellos_per_second = 2;
  Fixture f(o);
  CHECK(f.book.Hello("a", "a", 1, f.now).kind == Admission::Kind::kWelcome);
  CHECK(f.book.Hello("b", "b", 1, f.now).kind == Admission::Kind::kWelcome);
  CHECK(f.book.Hello("c", "c", 1, f.now).kind == Admission::Kind::kIgnore);
  f.now += seconds(1);
  CHECK(f.book.Hello("c", "c", 1, f.now).kind == Admission::Kind::kWelcome);
  CHECK(f.book.Hello("d", "d", 1, f.now).kind == Admission::Kind::kRefuseFull);
  // A known worker's hello again is always answered.
  CHECK(f.book.Hello("a", "a", 1, f.now).kind == Admission::Kind::kWelcome);
}

TEST_CASE("a known worker's repeated hello is welcomed without a second 'joined' line",
          "[master][book]") {
  // A worker told "say hello first" by a resumed master says hello once per
  // such answer; the log said "joined" each time.
  std::ostringstream lines;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(lines);
  const std::shared_ptr<spdlog::logger> previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("book-test", sink));
  Fixture f(Fixture::Defaults());
  for (int i = 0; i < 3; ++i) {
    CHECK(f.book.Hello("a", "node-a", 1, f.now).kind == Admission::Kind::kWelcome);
  }
  CHECK(f.book.Hello("b", "node-b", 1, f.now).kind == Admission::Kind::kWelcome);
  spdlog::set_default_logger(previous);
  const std::string log = lines.str();
  size_t joined = 0;
  for (size_t at = log.find(" joined "); at != std::string::npos;
       at = log.find(" joined ", at + 1)) {
    ++joined;
  }
  CHECK(joined == 2);
  CHECK(log.find("worker node-a joined (1 threads); 1 worker(s)") != std::string::npos);
  CHECK(log.find("worker node-b joined (1 threads); 2 worker(s)") != std::string::npos);
}

TEST_CASE("host names are cut to 64 printable characters before they are logged",
          "[master][book]") {
  CHECK(SanitizeHost("node-7") == "node-7");
  CHECK(SanitizeHost("evil\n[info] forged line") == "evil?[info] forged line");
  const std::string long_name = SanitizeHost(std::string(20 << 20, 'x'));
  CHECK(long_name == std::string(64, 'x') + "...");
}

}  // namespace
}  // namespace forage::master
