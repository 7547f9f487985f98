// Bytes and messages that no honest worker sends, thrown at the master's port
// while a real evolution runs: the master drops or refuses each one, keeps
// serving, and the run ends exactly as it would have without them.
#include <catch2/catch.hpp>
#include <functional>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "../common/zmq_util.h"
#include "evolution_runs.h"
#include "forage/sim_core/rng.h"

namespace forage::testing {
namespace {

std::string PseudoRandomBytes(size_t n, uint64_t seed) {
  sim::Rng rng(seed);
  std::string bytes(n, '\0');
  for (char& c : bytes) c = static_cast<char>(rng.NextU64() & 0xff);
  return bytes;
}

// A plausible result (two trials of 8 robots) for (generation, individual).
pb::Envelope ResultEnvelope(int generation, int individual, uint64_t task_id) {
  pb::Envelope e;
  pb::Result* r = e.mutable_result();
  r->set_task_id(task_id);
  r->set_generation(generation);
  r->set_individual(individual);
  for (int t = 0; t < 2; ++t) {
    pb::TrialMetrics* m = r->add_trials();
    m->set_deliveries(3);
    m->set_pickups(4);
    m->set_robot_count(8);
    m->set_length_seconds(180);
  }
  r->set_fitness(3.0);
  r->set_seconds(0.5);
  return e;
}

pb::Envelope HelloEnvelope(const std::string& host) {
  pb::Envelope e;
  e.mutable_hello()->set_build_id(proto::BuildId());
  e.mutable_hello()->set_threads(1);
  e.mutable_hello()->set_host(host);
  return e;
}

// Says hello until the master answers, as a real worker does (it says hello
// again after 3 s of silence), for up to kShortTimeout; the answer or nullopt.
std::optional<pb::Envelope> SayHello(Dealer& peer, const pb::Envelope& hello) {
  std::optional<pb::Envelope> answer;
  for (int tries = 0; tries < 10 && !answer; ++tries) {
    peer.Send(hello);
    answer = peer.Receive(3s);
  }
  return answer;
}

int StatOf(const std::string& log, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(log, m, std::regex(name + R"( (\d+))"))) return -1;
  return std::stoi(m[1]);
}

// Everything a hostile or broken peer might send, each answered or dropped.
// Returns how many tasks the master gave the fake worker among them.
int Misbehave(zmq::context_t& ctx, const std::string& endpoint, int port) {
  static int monitors = 0;
  int tasks_given = 0;

  // Not ZeroMQ at all: random bytes, and an HTTP request, on raw TCP.
  CHECK(RawTcpSend(port, PseudoRandomBytes(4096, 1), 5s));
  CHECK(RawTcpSend(port, "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", 5s));

  {
    // Random bytes and a truncated Envelope as ZeroMQ frames, then a
    // heartbeat before any hello, which the master answers: it read the
    // frames before it (in order) and is still serving this peer.
    Dealer peer(ctx, endpoint);
    const std::string random = PseudoRandomBytes(1000, 2);
    pb::Envelope result = ResultEnvelope(0, 0, proto::TaskId(0, 0));
    const std::string valid = proto::Frame(result);
    const std::string truncated = valid.substr(0, valid.size() / 2);
    REQUIRE_FALSE(ParseEnvelope(truncated));
    peer.SendBytes(random);
    peer.SendBytes(truncated);
    pb::Envelope beat;
    beat.mutable_heartbeat();
    peer.Send(beat);
    const auto reply = peer.Receive(kShortTimeout);
    REQUIRE(reply);
    REQUIRE(reply->has_error());
    CHECK(reply->error().code() == pb::UNKNOWN_WORKER);
  }
  {
    // A hello of another protocol version is refused with a reason.
    Dealer peer(ctx, endpoint);
    pb::Envelope hello = HelloEnvelope("future-worker");
    hello.set_protocol_version(99);
    peer.SendBytes(hello.SerializeAsString());
    const auto reply = peer.Receive(kShortTimeout);
    REQUIRE(reply);
    REQUIRE(reply->has_error());
    CHECK(reply->error().code() == pb::REFUSED_PROTOCOL);
    CHECK(reply->error().message().find("99") != std::string::npos);
  }
  {
    // A hello from another build is refused with both builds named.
    Dealer peer(ctx, endpoint);
    pb::Envelope hello = HelloEnvelope("other-build");
    hello.mutable_hello()->set_build_id("0.0.0-000000000000-Other");
    peer.Send(hello);
    const auto reply = peer.Receive(kShortTimeout);
    REQUIRE(reply);
    REQUIRE(reply->has_error());
    CHECK(reply->error().code() == pb::REFUSED_BUILD);
    CHECK(reply->error().message().find("0.0.0-000000000000-Other") != std::string::npos);
    CHECK(reply->error().message().find(proto::BuildId()) != std::string::npos);
  }
  {
    // A result from a peer that never said hello, for a task of no generation
    // (never accepted, nothing to compare it with: dropped).
    Dealer peer(ctx, endpoint);
    peer.Send(ResultEnvelope(2000, 1, proto::TaskId(2000, 1)));
    const auto reply = peer.Receive(kShortTimeout);
    REQUIRE(reply);
    REQUIRE(reply->has_error());
    CHECK(reply->error().code() == pb::UNKNOWN_WORKER);
  }
  {
    // A 200 kB frame (a hello, valid but for its size) over --max-message-bytes
    // 65536: ZeroMQ disconnects the peer before the master reads it.
    // Its own context: nothing this peer leaves behind can touch later peers.
    zmq::context_t own(1);
    Dealer peer(own, endpoint);
    SocketMonitor monitor(own, peer.socket(), "oversized-" + std::to_string(++monitors));
    pb::Envelope hello = HelloEnvelope("oversized-" + std::string(200000, 'x'));
    peer.Send(hello);
    CHECK(monitor.WaitFor(ZMQ_EVENT_DISCONNECTED, kShortTimeout));
  }
  {
    // A welcomed peer that sends a result for a task nobody gave it, and a
    // result whose task id (one it holds, when it holds one) does not match
    // its generation and individual. Then it hands back the tasks it was
    // given, as a leaving worker does: every one of them must be computed
    // by someone else.
    Dealer peer(ctx, endpoint);
    const auto welcome = SayHello(peer, HelloEnvelope("fake-peer"));
    REQUIRE(welcome);
    REQUIRE(welcome->has_welcome());
    std::vector<pb::Task> tasks;
    std::optional<pb::Envelope> reply;
    while (tasks.size() < 2 && (reply = peer.Receive(1s))) {
      if (reply->has_task()) tasks.push_back(reply->task());
    }
    peer.Send(ResultEnvelope(1000, 0, proto::TaskId(1000, 0)));
    if (!tasks.empty()) {
      const pb::Task& held = tasks.front();
      peer.Send(ResultEnvelope(held.generation(), held.individual() + 1, held.task_id()));
    } else {
      peer.Send(ResultEnvelope(0, 2, proto::TaskId(0, 3)));
    }
    // Collect whatever else the master queues on this peer, then leave.
    while ((reply = peer.Receive(300ms))) {
      if (reply->has_task()) tasks.push_back(reply->task());
    }
    pb::Envelope bye;
    bye.mutable_bye()->set_reason("fake peer leaving");
    for (const pb::Task& t : tasks) bye.mutable_bye()->add_returned_task_ids(t.task_id());
    peer.SetLinger(5000);
    peer.Send(bye);
    tasks_given = static_cast<int>(tasks.size());
  }
  return tasks_given;
}

TEST_CASE("garbage, malformed and out-of-turn messages leave a running evolution unharmed",
          "[master][integration][robustness]") {
  TempDir tmp("hostile");
  const RunOutcome reference = RunReference(tmp);

  const std::string dir = tmp / "run";
  Process master(LoopbackEvolveArgs(dir, {"--max-message-bytes", "65536"}), tmp / "master");
  const std::string endpoint = WaitForEndpoint(dir, master);
  INFO(master.Output());
  const int port = PortOf(endpoint);
  REQUIRE(port > 0);
  zmq::context_t ctx(1);

  // First while generation 0 waits for its first worker: the fake worker is
  // the only one, so it is given a task (one only: a new peer is on
  // probation), and the task id it garbles is the one it holds.
  const int given = Misbehave(ctx, endpoint, port);
  CHECK(given == 1);
  REQUIRE(master.Running());
  CHECK(QueryRunDb(
            dir, [](RunDb& db) { return db.Evaluations(); }, int64_t{-1}) == 0);

  // Then again while an honest worker computes: slowed down (150 ms per
  // result) so that the run is still going when the test is done misbehaving.
  Process honest(WorkerArgs(endpoint, "honest", 150), tmp / "honest");
  REQUIRE(WaitFor([&] {
    return !master.Running() ||
           QueryRunDb(
               dir, [](RunDb& db) { return db.Evaluations(); }, int64_t{0}) >= 1;
  }));
  REQUIRE(master.Running());
  Misbehave(ctx, endpoint, port);
  // All of the above happened while the evolution was running.
  {
    const int complete = QueryRunDb(
        dir, [](RunDb& db) { return db.Generations(); }, -1);
    INFO("generations complete after the attacks: " << complete);
    CHECK(master.Running());
    CHECK(complete < kTinyGenerations);
  }

  const auto status = master.Wait();
  INFO(master.Output() << honest.Output());
  REQUIRE(status);
  REQUIRE(status->ok());
  const auto honest_status = honest.Wait();
  REQUIRE(honest_status);
  CHECK(honest_status->ok());

  const std::string log = master.Stderr();  // the master logs to stderr
  // At least the five frames per round that the master read and could not
  // use: random bytes, the truncated envelope, the early heartbeat, the
  // version-99 hello and the early result (the raw TCP garbage adds some,
  // read as ZMTP 1.0 frames).
  CHECK(StatOf(log, "frames dropped") >= 2 * 5);
  CHECK(StatOf(log, "results rejected") == 2);
  CHECK(StatOf(log, "determinism errors") == 0);
  CHECK(log.find("dropped a result from fake-peer for unknown task (generation 1000, "
                 "individual 0)") != std::string::npos);
  CHECK(log.find("rejected a result from fake-peer: task id does not match") != std::string::npos);
  CHECK(log.find("worker oversized-") == std::string::npos);

  const RunOutcome outcome = ReadOutcome(dir);
  CHECK(Workers(outcome.rows) == std::set<std::string>{"honest"});
  CheckSameOutcome(outcome, reference);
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
  // Answers `task` with a made-up result that passes the master's checks
  // (one delivery per trial): how a peer earns its way out of probation.
  void Answer(const pb::Task& task) {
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
    peer_.Send(e);
  }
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
std::optional<pb::Envelope> StoredAsResult(const std::string& dir, int generation, int individual) {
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

}  // namespace
}  // namespace forage::testing
