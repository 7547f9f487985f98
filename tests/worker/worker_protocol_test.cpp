// A real forage-worker process against a master played by the test: a ROUTER
// on 127.0.0.1 that speaks the wire protocol (proto/wire.proto) by hand.
#include <catch2/catch.hpp>
#include <csignal>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "../common/process_util.h"
#include "../common/zmq_util.h"
#include "forage/proto/config_loader.h"
#include "forage/sim_core/world.h"
#include "forage/worker/trials/metrics_proto.h"

namespace forage::testing {
namespace {

// The test's side of one worker connection. Every wait keeps the worker alive
// with heartbeats (it presumes a master silent for 3 s gone).
class FakeMaster {
 public:
  explicit FakeMaster(const std::string& bind = "tcp://127.0.0.1:*")
      : ctx_(1), router_(ctx_, bind) {}
  const std::string& endpoint() const { return router_.endpoint(); }

  // The next message from the worker that is not a heartbeat; nullopt after
  // `timeout`. A frame that is not an Envelope fails the test.
  std::optional<pb::Envelope> Next(std::chrono::milliseconds timeout = kShortTimeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (!identity_.empty() && std::chrono::steady_clock::now() - last_beat_ > 300ms) {
        // The worker may have said Bye and gone since it last wrote: its
        // queued messages are still to be read, so a heartbeat that finds
        // no peer is not an error.
        pb::Envelope beat;
        beat.mutable_heartbeat();
        router_.TrySend(identity_, std::move(beat));
        last_beat_ = std::chrono::steady_clock::now();
      }
      const auto m = router_.Receive(100ms);
      if (!m) continue;
      identity_ = m->identity;
      REQUIRE(m->parts == 1);
      const std::optional<pb::Envelope> e = ParseEnvelope(m->bytes);
      REQUIRE(e);
      CHECK(e->protocol_version() == proto::kProtocolVersion);
      if (e->has_heartbeat()) {
        ++heartbeats_;
        continue;
      }
      return e;
    }
    return std::nullopt;
  }

  // Heartbeats received from the worker so far.
  int heartbeats() const { return heartbeats_; }
  // Keeps the connection alive for `d`, expecting nothing but heartbeats.
  void Listen(std::chrono::milliseconds d) { CHECK_FALSE(Next(d)); }

  void Send(pb::Envelope e) {
    REQUIRE_FALSE(identity_.empty());
    router_.Send(identity_, std::move(e));
  }

  // Receives the worker's hello and welcomes it.
  pb::Hello Welcome() {
    const auto hello = Next();
    REQUIRE(hello);
    REQUIRE(hello->has_hello());
    pb::Envelope welcome;
    welcome.mutable_welcome()->set_run_id("test-run");
    welcome.mutable_welcome()->set_heartbeat_ms(proto::kHeartbeatMs);
    welcome.mutable_welcome()->set_max_in_flight(4);
    Send(welcome);
    return hello->hello();
  }

 private:
  zmq::context_t ctx_;
  Router router_;
  std::string identity_;
  std::chrono::steady_clock::time_point last_beat_{};
  int heartbeats_ = 0;
};

std::vector<std::string> WorkerArgs(const std::string& endpoint, int threads,
                                    const std::string& name) {
  return {BinaryPath("forage-worker"), "--connect", endpoint, "--threads",
          std::to_string(threads),     "--name",    name};
}

// configs/demo.textproto's message (MPFA, 16 robots, 256 targets), `length_seconds` long.
pb::ExperimentConfig DemoConfig(double length_seconds) {
  proto::LoadedConfig loaded;
  std::vector<proto::ConfigError> errors;
  const bool ok = proto::LoadExperimentFile(SourcePath("configs/demo.textproto"), &loaded, &errors);
  INFO(proto::FormatErrors(errors));
  REQUIRE(ok);
  loaded.proto.set_length_seconds(length_seconds);
  return loaded.proto;
}

pb::Envelope TaskEnvelope(int generation, int individual, const pb::ExperimentConfig& config,
                          const std::vector<uint64_t>& seeds) {
  pb::Envelope e;
  pb::Task* t = e.mutable_task();
  t->set_task_id(proto::TaskId(generation, individual));
  t->set_run_id("test-run");
  t->set_generation(generation);
  t->set_individual(individual);
  *t->mutable_genome() = config.genome();
  for (uint64_t s : seeds) t->add_trial_seeds(s);
  *t->mutable_config() = config;
  return e;
}

TEST_CASE("a worker answers a malformed task with BAD_TASK and goes on serving the next task",
          "[worker][integration][protocol]") {
  TempDir tmp("worker-tasks");
  FakeMaster master;
  Process worker(WorkerArgs(master.endpoint(), 2, "worker-under-test"), tmp / "worker");
  INFO(worker.Output());

  const pb::Hello hello = master.Welcome();
  CHECK(hello.build_id() == proto::BuildId());
  CHECK_FALSE(hello.build_id().empty());
  CHECK(hello.threads() == 2);
  CHECK(hello.host() == "worker-under-test");
  CHECK(hello.pid() == worker.pid());

  const pb::ExperimentConfig config = DemoConfig(60);
  const std::vector<uint64_t> seeds = {11, 22};

  struct Malformed {
    const char* what;
    pb::Envelope envelope;
  };
  std::vector<Malformed> malformed;
  {
    pb::Envelope e = TaskEnvelope(1, 0, config, seeds);
    e.mutable_task()->clear_config();
    malformed.push_back({"no config", e});
  }
  {
    pb::Envelope e = TaskEnvelope(1, 1, config, seeds);
    e.mutable_task()->mutable_genome()->set_pss(7);
    malformed.push_back({"a genome with pss = 7", e});
  }
  {
    pb::Envelope e = TaskEnvelope(1, 2, config, seeds);
    e.mutable_task()->set_individual(3);
    malformed.push_back({"a task id that is not (generation << 32) | individual", e});
  }
  {
    pb::Envelope e = TaskEnvelope(1, 4, config, seeds);
    e.mutable_task()->clear_trial_seeds();
    malformed.push_back({"no trial seeds", e});
  }
  {
    pb::Envelope e = TaskEnvelope(1, 5, config, seeds);
    e.mutable_task()->clear_genome();
    malformed.push_back({"no genome", e});
  }
  {
    pb::Envelope e = TaskEnvelope(1, 6, config, seeds);
    e.mutable_task()->mutable_config()->set_robots(0);
    malformed.push_back({"a config with 0 robots", e});
  }
  for (Malformed& m : malformed) {
    INFO("malformed task: " << m.what);
    const uint64_t id = m.envelope.task().task_id();
    master.Send(m.envelope);
    const auto reply = master.Next();
    REQUIRE(reply);
    REQUIRE(reply->has_error());
    CHECK(reply->error().code() == pb::BAD_TASK);
    CHECK(reply->error().task_id() == id);
    CHECK_FALSE(reply->error().message().empty());
  }

  // Still serving: a valid task gets its result, which is what the simulator
  // gives for the same config, genome and seeds.
  master.Send(TaskEnvelope(3, 5, config, seeds));
  const auto reply = master.Next();
  REQUIRE(reply);
  INFO(reply->DebugString());
  REQUIRE(reply->has_result());
  const pb::Result& result = reply->result();
  CHECK(result.task_id() == proto::TaskId(3, 5));
  CHECK(result.generation() == 3);
  CHECK(result.individual() == 5);
  REQUIRE(result.trials_size() == 2);
  CHECK(result.fitness() == (result.trials(0).deliveries() + result.trials(1).deliveries()) / 2.0);

  proto::LoadedConfig loaded;
  std::vector<proto::ConfigError> errors;
  REQUIRE(proto::LoadExperimentMessage(config, "demo", &loaded, &errors));
  for (int i = 0; i < 2; ++i) {
    INFO("trial " << i);
    const sim::TrialResult local =
        sim::RunTrial(loaded.trial, loaded.genome, seeds[static_cast<size_t>(i)]);
    REQUIRE(local.ok());
    pb::TrialMetrics expected;
    worker::ToProto(local.metrics, seeds[static_cast<size_t>(i)], &expected);
    CHECK(result.trials(i).seed() == seeds[static_cast<size_t>(i)]);
    CHECK(result.trials(i).robot_count() == 16);
    CHECK(result.trials(i).DebugString() == expected.DebugString());
    CHECK(result.trials(i).SerializeAsString() == expected.SerializeAsString());
  }
  CHECK(result.trials(0).deliveries() + result.trials(1).deliveries() > 0);

  // A config that scores pickups (model.fitness_count) gets the same trials
  // and their mean pickups as its fitness.
  pb::ExperimentConfig by_pickups = config;
  by_pickups.mutable_model()->set_fitness_count(pb::PICKUPS);
  master.Send(TaskEnvelope(3, 6, by_pickups, seeds));
  const auto scored = master.Next();
  REQUIRE(scored);
  REQUIRE(scored->has_result());
  const pb::Result& picked = scored->result();
  REQUIRE(picked.trials_size() == 2);
  for (int i = 0; i < 2; ++i) {
    CHECK(picked.trials(i).SerializeAsString() == result.trials(i).SerializeAsString());
  }
  CHECK(picked.fitness() == (picked.trials(0).pickups() + picked.trials(1).pickups()) / 2.0);
  // Robots still carrying at the end: the two counts differ, so the check above can fail.
  CHECK(picked.trials(0).pickups() + picked.trials(1).pickups() >
        picked.trials(0).deliveries() + picked.trials(1).deliveries());
}

TEST_CASE("a worker refused by the master exits with a non-zero code and prints the reason",
          "[worker][integration][protocol]") {
  const pb::ErrorCode code = GENERATE(pb::REFUSED_BUILD, pb::REFUSED_PROTOCOL);
  TempDir tmp("worker-refused");
  FakeMaster master;
  Process worker(WorkerArgs(master.endpoint(), 1, "refused-worker"), tmp / "worker");
  const auto hello = master.Next();
  REQUIRE(hello);
  REQUIRE(hello->has_hello());
  const std::string reason =
      "this test master refuses build " + hello->hello().build_id() + " (marker 7f3a)";
  pb::Envelope refusal;
  refusal.mutable_error()->set_code(code);
  refusal.mutable_error()->set_message(reason);
  master.Send(refusal);

  const auto status = worker.Wait(kShortTimeout);
  INFO(worker.Output());
  REQUIRE(status);
  CHECK(status->exited);
  CHECK(status->code == 1);
  CHECK(worker.Output().find(reason) != std::string::npos);
}

// A loopback port that nothing listens on (bound, read and released).
std::string FreeEndpoint() {
  zmq::context_t ctx(1);
  Router probe(ctx);
  return probe.endpoint();
}

TEST_CASE("a worker started before its master retries with a doubling back-off and joins it",
          "[worker][integration][protocol]") {
  TempDir tmp("worker-backoff");
  const std::string endpoint = FreeEndpoint();
  // --heartbeat-ms 250: a silent master is given up after 0.75 s, not 3 s.
  std::vector<std::string> args = WorkerArgs(endpoint, 1, "early-worker");
  args.insert(args.end(), {"--heartbeat-ms", "250"});
  Process worker(args, tmp / "worker");
  REQUIRE(WaitFor([&] {
    return worker.Stdout().find("in 2000 ms") != std::string::npos || !worker.Running();
  }));
  const std::string log = worker.Stdout();
  INFO(log);
  const size_t first = log.find("reconnecting to " + endpoint + " in 1000 ms");
  REQUIRE(first != std::string::npos);
  CHECK(log.find("reconnecting to " + endpoint + " in 2000 ms", first) != std::string::npos);

  // The master appears on that endpoint: the worker's next try joins it.
  // (Every hello is welcomed: one may come from a try that gave up already.)
  FakeMaster master(endpoint);
  const auto joined = [&] {
    return worker.Stdout().find("connected to " + endpoint) != std::string::npos;
  };
  const auto deadline = std::chrono::steady_clock::now() + kShortTimeout;
  while (!joined() && std::chrono::steady_clock::now() < deadline) {
    const auto e = master.Next(100ms);
    if (e && e->has_hello()) {
      CHECK(e->hello().host() == "early-worker");
      pb::Envelope welcome;
      welcome.mutable_welcome()->set_run_id("test-run");
      welcome.mutable_welcome()->set_heartbeat_ms(250);
      welcome.mutable_welcome()->set_max_in_flight(2);
      master.Send(welcome);
    }
  }
  INFO(worker.Output());
  CHECK(joined());
  worker.Signal(SIGTERM);
  const auto status = worker.Wait();
  REQUIRE(status);
  CHECK(status->ok());
}

TEST_CASE("SIGTERM makes a busy worker hand back its unfinished tasks in a Bye and exit 0",
          "[worker][integration][protocol][signals]") {
  TempDir tmp("worker-sigterm");
  FakeMaster master;
  Process worker(WorkerArgs(master.endpoint(), 1, "busy-worker"), tmp / "worker");
  INFO(worker.Output());
  master.Welcome();

  // Two tasks of 16 long trials each (64 robots, 1024 targets, 4 h): many
  // seconds of work on one thread.
  pb::ExperimentConfig config = DemoConfig(4 * 3600);
  config.set_robots(64);
  config.set_targets(1024);
  std::vector<uint64_t> seeds;
  for (uint64_t s = 1; s <= 16; ++s) seeds.push_back(s);
  master.Send(TaskEnvelope(2, 0, config, seeds));
  master.Send(TaskEnvelope(2, 1, config, seeds));
  // The worker reads in order: once it has rejected this one, it holds both.
  pb::Envelope bad = TaskEnvelope(2, 2, config, seeds);
  bad.mutable_task()->clear_config();
  master.Send(bad);
  const auto rejected = master.Next();
  REQUIRE(rejected);
  REQUIRE(rejected->has_error());
  REQUIRE(rejected->error().task_id() == proto::TaskId(2, 2));

  // While its only thread computes, the worker's I/O thread still heartbeats
  // (every 1 s): the master does not take a busy worker for a dead one.
  const int before = master.heartbeats();
  master.Listen(3500ms);
  CHECK(master.heartbeats() - before >= 2);

  worker.Signal(SIGTERM);
  // The master reads late, as a loaded one does: by then the worker may have
  // sent its Bye and gone, and the Bye must still arrive.
  std::this_thread::sleep_for(500ms);
  const auto bye = master.Next();
  REQUIRE(bye);
  INFO(bye->DebugString());
  REQUIRE(bye->has_bye());
  const std::set<uint64_t> returned(bye->bye().returned_task_ids().begin(),
                                    bye->bye().returned_task_ids().end());
  CHECK(returned == std::set<uint64_t>{proto::TaskId(2, 0), proto::TaskId(2, 1)});
  CHECK(bye->bye().returned_task_ids_size() == 2);

  const auto status = worker.Wait();
  INFO(worker.Output());
  REQUIRE(status);
  CHECK(status->ok());
}

}  // namespace
}  // namespace forage::testing
