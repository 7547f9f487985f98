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
#include "fake_peer.h"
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

}  // namespace
}  // namespace forage::testing
