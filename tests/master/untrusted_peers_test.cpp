// Peers that are welcomed and then misbehave, against a real evolution: a
// stalled worker's late answers, workers that hold tasks and never answer,
// answer wrongly, or crowd the master, and a task that kills its workers.
// The run ends exactly as an undisturbed run, or stops naming the cause.
#include <catch2/catch.hpp>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "../common/zmq_util.h"
#include "evolution_runs.h"
#include "fake_peer.h"

namespace forage::testing {
namespace {

TEST_CASE(
    "a worker dropped as silent has its late results checked: other seeds are rejected, other "
    "trials are decided by a third evaluation, which quarantines the outvoted peer",
    "[master][integration][robustness]") {
  TempDir tmp("late");
  const RunOutcome reference = RunReference(tmp);
  const std::string dir = tmp / "run";
  Process master(LoopbackEvolveArgs(dir), tmp / "master");
  const std::string endpoint = WaitForEndpoint(dir, master);
  zmq::context_t ctx(1);

  // The stalled worker: takes a task of generation 0 (one: it is on
  // probation), then says nothing (as a SIGSTOPped or swapping worker would)
  // until the master drops it.
  FakeWorker stalled(ctx, endpoint, "stalled");
  REQUIRE(stalled.CollectTasks(1));
  const pb::Task task = stalled.tasks().front();

  // Two honest workers get the stalled one's task once it is dropped (3 s);
  // two, so that a third evaluation can come from one that has not made the
  // first.
  Process honest_a(WorkerArgs(endpoint, "honest-a", 150), tmp / "honest-a");
  Process honest_b(WorkerArgs(endpoint, "honest-b", 150), tmp / "honest-b");
  std::optional<pb::Envelope> stored;
  REQUIRE(WaitFor([&] {
    stored = StoredAsResult(dir, task.generation(), task.individual());
    return stored || !master.Running();
  }));
  INFO(master.Output());
  REQUIRE(master.Running());
  REQUIRE(master.Stderr().find("worker stalled silent for 3000 ms") != std::string::npos);

  // Now the stalled worker wakes up and sends what it "computed".
  pb::Envelope reseeded = *stored;
  reseeded.mutable_result()->mutable_trials(0)->set_seed(12345);
  stalled.Send(reseeded);  // other seeds: not the task's trials at all
  pb::Envelope different = *stored;
  pb::TrialMetrics* t = different.mutable_result()->mutable_trials(0);
  t->set_deliveries(t->deliveries() + 1);
  t->set_pickups(t->pickups() + 1);
  different.mutable_result()->set_fitness(different.result().fitness() +
                                          1.0 / different.result().trials_size());
  stalled.Send(different);  // other trials with the same seeds: a dispute
  // Each is answered "say hello first" (the master no longer knows this peer).
  for (int k = 0; k < 2; ++k) {
    const std::optional<pb::Error> answer = stalled.NextError();
    REQUIRE(answer);
    CHECK(answer->code() == pb::UNKNOWN_WORKER);
  }

  const auto status = master.Wait();
  INFO(master.Output() << honest_a.Output() << honest_b.Output());
  REQUIRE(status);
  REQUIRE(status->ok());
  const std::string log = master.Stderr();  // the master logs to stderr
  CHECK(StatOf(log, "determinism errors") == 1);
  CHECK(StatOf(log, "disputes resolved") == 1);
  CHECK(StatOf(log, "workers quarantined") == 1);
  CHECK(StatOf(log, "results rejected") == 1);
  CHECK(log.find("seed 12345") != std::string::npos);
  CHECK(log.find("worker stalled is quarantined: outvoted on generation " +
                 std::to_string(task.generation()) + ", individual " +
                 std::to_string(task.individual())) != std::string::npos);
  CHECK(log.find("the third evaluation agrees with the accepted result") != std::string::npos);
  // The run itself is as if the stalled worker had never been there.
  const RunOutcome outcome = ReadOutcome(dir);
  CHECK(Workers(outcome.rows) == std::set<std::string>{"honest-a", "honest-b"});
  CheckSameOutcome(outcome, reference);
}

TEST_CASE(
    "a task that keeps losing its workers is retried alone, and the run stops naming it, not "
    "the tasks that shared a worker with it",
    "[master][integration][robustness]") {
  TempDir tmp("retry-cap");
  const std::string dir = tmp / "run";
  Process master(LoopbackEvolveArgs(dir, {"--max-attempts", "2"}), tmp / "master");
  const std::string endpoint = WaitForEndpoint(dir, master);
  INFO(master.Output());
  zmq::context_t ctx(1);

  // Losses count against a genome only on proven workers, so each fake
  // worker first answers one task (made up, valid), then takes more.
  const auto prove = [](FakeWorker& w, const std::function<void()>& pump_others) {
    REQUIRE(WaitFor([&] {
      pump_others();
      w.Pump();
      return !w.tasks().empty();
    }));
    w.Answer(w.tasks().front());
  };
  // `first` proves itself, takes two tasks of generation 0 and dies holding them (silent).
  auto first = std::make_unique<FakeWorker>(ctx, endpoint, "first");
  prove(*first, [] {});
  REQUIRE(WaitFor([&] {
    first->Pump();
    return first->tasks().size() == 3;
  }));
  const std::vector<pb::Task> lost(first->tasks().begin() + 1, first->tasks().end());
  // `busy` proves itself and takes the generation's other four, and keeps them,
  // alive, to the end.
  FakeWorker busy(ctx, endpoint, "busy", /*threads=*/3);
  prove(busy, [&] { first->Pump(); });
  REQUIRE(WaitFor([&] {
    first->Pump();
    busy.Pump();
    return static_cast<int>(busy.tasks().size()) == kTinyPopulation - 3;
  }));
  first.reset();

  // Once `first` is dropped, its two tasks have failed once each: both are
  // on their last attempt. `third` answers one of them (it is on probation,
  // and is given one task), then gets the other alone, and dies holding it.
  auto third = std::make_unique<FakeWorker>(ctx, endpoint, "third");
  prove(*third, [&] { busy.Pump(); });
  REQUIRE(WaitFor([&] {
    busy.Pump();
    third->Pump();
    return third->tasks().size() == 2 || !master.Running();
  }));
  for (int k = 0; k < 10; ++k) {  // half a second more: nothing else arrives
    busy.Pump();
    third->Pump();
  }
  REQUIRE(third->tasks().size() == 2);
  const pb::Task answered = third->tasks().front();
  const pb::Task doomed = third->tasks().back();
  CHECK(((doomed.task_id() == lost[0].task_id() && answered.task_id() == lost[1].task_id()) ||
         (doomed.task_id() == lost[1].task_id() && answered.task_id() == lost[0].task_id())));
  third.reset();

  // Its second loss uses up the doomed task's attempts: the run stops, naming it.
  REQUIRE(WaitFor([&] {
    busy.Pump();
    return !master.Running();
  }));
  const auto status = master.Wait();
  REQUIRE(status);
  CHECK(status->code == 1);
  const std::string err = master.Stderr();
  const std::string named =
      "task of generation 0, individual " + std::to_string(doomed.individual()) + " failed 2 times";
  INFO(named);
  CHECK(err.find(named) != std::string::npos);
  CHECK(err.find("(last: worker third ") != std::string::npos);  // lost with it
  CHECK(CountOccurrences(err, "failed 2 times") == 1);
  CHECK(err.find("forage-master resume " + dir) != std::string::npos);
}
TEST_CASE(
    "a worker that holds tasks and never answers, and one that answers every task wrongly, "
    "are quarantined, and the run is unchanged",
    "[master][integration][robustness]") {
  TempDir tmp("untrusted");
  const RunOutcome reference = RunReference(tmp);
  const std::string dir = tmp / "run";
  Process master(LoopbackEvolveArgs(dir, {"--min-task-deadline", "0.5"}), tmp / "master");
  const std::string endpoint = WaitForEndpoint(dir, master);
  INFO(master.Output());
  zmq::context_t ctx(1);

  // Both join before any honest worker, so they are given tasks first.
  FakeWorker mute(ctx, endpoint, "mute");  // heartbeats, never answers
  FakeWorker liar(ctx, endpoint, "liar");  // answers every task with a wrong fitness
  size_t answered = 0;
  const auto misbehave = [&] {
    mute.Pump(5ms);
    liar.Pump(5ms);
    for (; answered < liar.tasks().size(); ++answered) {
      pb::Envelope e = liar.MadeUpResult(liar.tasks()[answered]);
      e.mutable_result()->set_fitness(e.result().fitness() + 1);
      liar.Send(e);
    }
  };
  REQUIRE(WaitFor([&] {
    misbehave();
    return !mute.tasks().empty() && answered >= 1;
  }));
  Process honest_a(WorkerArgs(endpoint, "honest-a", 20), tmp / "honest-a");
  Process honest_b(WorkerArgs(endpoint, "honest-b", 20), tmp / "honest-b");
  REQUIRE(WaitFor(
      [&] {
        misbehave();
        return !master.Running();
      },
      120s));

  const auto status = master.Wait();
  INFO(master.Output() << honest_a.Output() << honest_b.Output());
  REQUIRE(status);
  REQUIRE(status->ok());
  const std::string log = master.Stderr();
  CHECK(StatOf(log, "workers quarantined") == 2);
  CHECK(StatOf(log, "deadlines missed") >= 3);
  CHECK(StatOf(log, "results rejected") >= 3);
  CHECK(log.find("worker mute is quarantined: missed a deadline (3 strikes)") != std::string::npos);
  CHECK(log.find("worker liar is quarantined: sent an invalid result (3 strikes)") !=
        std::string::npos);
  const RunOutcome outcome = ReadOutcome(dir);
  CHECK(Workers(outcome.rows) == std::set<std::string>{"honest-a", "honest-b"});
  CheckSameOutcome(outcome, reference);
}

TEST_CASE("500 peers that say hello and fall silent neither stop nor change the run",
          "[master][integration][robustness]") {
  TempDir tmp("idle-flood");
  const RunOutcome reference = RunReference(tmp);
  const std::string dir = tmp / "run";
  Process master(LoopbackEvolveArgs(dir), tmp / "master");
  const std::string endpoint = WaitForEndpoint(dir, master);
  INFO(master.Output());
  zmq::context_t ctx(1);
  ctx.set(zmq::ctxopt::max_sockets, 1024);
  std::vector<std::unique_ptr<Dealer>> idle;
  for (int k = 0; k < 500; ++k) {
    idle.push_back(std::make_unique<Dealer>(ctx, endpoint));
    idle.back()->Send(HelloEnvelope("idle-" + std::to_string(k)));
  }
  Process honest(WorkerArgs(endpoint, "honest", 0), tmp / "honest");
  const auto status = master.Wait();
  INFO(master.Output() << honest.Output());
  REQUIRE(status);
  REQUIRE(status->ok());
  const std::string log = master.Stderr();
  CHECK(StatOf(log, "workers lost") >= 1);  // idle peers given a task, then dropped
  const RunOutcome outcome = ReadOutcome(dir);
  CHECK(Workers(outcome.rows) == std::set<std::string>{"honest"});
  CheckSameOutcome(outcome, reference);
}

}  // namespace
}  // namespace forage::testing
