// CURVE authentication with real processes over loopback TCP: keys made by
// `keygen`, a master that admits only the authorized worker key, workers
// without keys or with other keys refused, and the same answer as ever.
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <csignal>
#include <set>
#include <string>

#include "../common/zmq_util.h"
#include "evolution_runs.h"
#include "fake_peer.h"

namespace forage::testing {
namespace {

std::string Keygen(const TempDir& tmp, const std::string& name) {
  const std::string dir = tmp / name;
  const RunOutput r = RunCommand({MasterBinary(), "keygen", dir}, tmp / ("keygen-" + name));
  INFO(r.Describe());
  REQUIRE(r.code() == 0);
  return dir;
}

int ModeOf(const std::string& path) {
  struct stat st {};
  REQUIRE(stat(path.c_str(), &st) == 0);
  return static_cast<int>(st.st_mode & 0777);
}

TEST_CASE(
    "keygen writes a master pair, a worker pair and the authorized list, and never "
    "overwrites them",
    "[master][integration][curve]") {
  TempDir tmp("keygen");
  const std::string dir = Keygen(tmp, "keys");
  CHECK(ModeOf(dir + "/master.key_secret") == 0600);
  CHECK(ModeOf(dir + "/worker.key_secret") == 0600);
  const std::string worker_public = ReadFile(dir + "/worker.key");
  const std::string authorized = ReadFile(dir + "/authorized_workers");
  const size_t at = worker_public.find("public-key = \"");
  REQUIRE(at != std::string::npos);
  CHECK(authorized.find(worker_public.substr(at + 14, 40)) != std::string::npos);
  CHECK(ReadFile(dir + "/master.key").find("secret-key") == std::string::npos);

  const std::string before = ReadFile(dir + "/master.key_secret");
  const RunOutput again = RunCommand({MasterBinary(), "keygen", dir}, tmp / "again");
  CHECK(again.code() == 2);
  CHECK(again.err.find("exists already") != std::string::npos);
  CHECK(ReadFile(dir + "/master.key_secret") == before);

  // A secret others may read is refused, with the fix named.
  REQUIRE(chmod((dir + "/worker.key_secret").c_str(), 0644) == 0);
  const RunOutput worker =
      RunCommand({WorkerBinary(), "--connect", "tcp://127.0.0.1:1", "--keys", dir}, tmp / "worker");
  INFO(worker.Describe());
  CHECK(worker.code() == 2);
  CHECK(worker.err.find("chmod 600") != std::string::npos);
  // A public key given as the secret one is told so, not to chmod it.
  const RunOutput public_as_secret =
      RunCommand({WorkerBinary(), "--connect", "tcp://127.0.0.1:1", "--server-key",
                  dir + "/master.key", "--key", dir + "/worker.key"},
                 tmp / "public-as-secret");
  INFO(public_as_secret.Describe());
  CHECK(public_as_secret.code() == 2);
  CHECK(public_as_secret.err.find("use the NAME.key_secret file, not NAME.key") !=
        std::string::npos);
  CHECK(public_as_secret.err.find("chmod") == std::string::npos);
}

TEST_CASE(
    "a master with --keys admits only the authorized worker key: workers without keys or with "
    "other keys never join, and the run is the reference run",
    "[master][integration][curve]") {
  TempDir tmp("curve");
  const RunOutcome reference = RunReference(tmp);
  const std::string keys = Keygen(tmp, "keys");
  const std::string other = Keygen(tmp, "other");
  const std::string dir = tmp / "run";
  Process master({MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--bind",
                  "tcp://127.0.0.1:*", "--local-workers", "0", "--keys", keys},
                 tmp / "master");
  const std::string endpoint = WaitForEndpoint(dir, master);
  REQUIRE_FALSE(endpoint.empty());

  Process plain({WorkerBinary(), "--connect", endpoint, "--threads", "1", "--name", "plain"},
                tmp / "plain");
  // The master's true public key, but a worker key it has not authorized.
  Process wrong({WorkerBinary(), "--connect", endpoint, "--threads", "1", "--name", "wrong",
                 "--server-key", keys + "/master.key", "--key", other + "/worker.key_secret"},
                tmp / "wrong");
  // Keys of another master altogether: the handshake cannot even start.
  Process foreign({WorkerBinary(), "--connect", endpoint, "--threads", "1", "--name", "foreign",
                   "--keys", other},
                  tmp / "foreign");
  zmq::context_t ctx(1);
  Dealer peer(ctx, endpoint);  // plain ZeroMQ, as any process on the network could
  peer.Send(HelloEnvelope("plain-peer"));
  CHECK_FALSE(peer.Receive(4s));  // no welcome, no refusal: nothing at all
  CHECK(QueryRunDb(
            dir, [](RunDb& db) { return db.Evaluations(); }, int64_t{-1}) == 0);
  CHECK(master.Running());

  Process authorized({WorkerBinary(), "--connect", endpoint, "--threads", "1", "--name",
                      "authorized", "--keys", keys, "--exit-when-done"},
                     tmp / "authorized");
  const auto status = master.Wait();
  INFO(master.Output() << authorized.Output());
  REQUIRE(status);
  REQUIRE(status->ok());
  for (Process* p : {&plain, &wrong, &foreign}) {
    p->Signal(SIGTERM);
    p->Wait();
  }
  const std::string log = master.Stderr();
  CHECK(log.find("is not an authorized worker key") != std::string::npos);  // the wrong key
  CHECK(log.find("worker plain") == std::string::npos);
  CHECK(log.find("worker wrong") == std::string::npos);
  CHECK(log.find("worker foreign") == std::string::npos);
  CHECK(wrong.Output().find("never welcomed") != std::string::npos);
  const RunOutcome outcome = ReadOutcome(dir);
  CHECK(Workers(outcome.rows) == std::set<std::string>{"authorized"});
  CheckSameOutcome(outcome, reference);
}

TEST_CASE("binding a non-loopback endpoint without keys is refused unless --insecure",
          "[master][integration][curve]") {
  TempDir tmp("insecure");
  const std::string dir = tmp / "run";
  const RunOutput r = RunCommand({MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--bind",
                                  "tcp://0.0.0.0:0", "--local-workers", "0"},
                                 tmp / "evolve");
  INFO(r.Describe());
  CHECK(r.code() == 2);
  CHECK(r.err.find("without --keys") != std::string::npos);
  CHECK(r.err.find("--insecure") != std::string::npos);
  CHECK_FALSE(FileExists(dir + "/run.db"));
}

TEST_CASE("a loopback run without --keys makes keys for its local workers in RUN_DIR/keys",
          "[master][integration][curve]") {
  TempDir tmp("run-keys");
  const std::string dir = tmp / "run";
  const RunOutput r =
      RunCommand({MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--local-workers", "1"},
                 tmp / "evolve");
  INFO(r.Describe());
  REQUIRE(r.code() == 0);
  CHECK(ModeOf(dir + "/keys") == 0700);
  CHECK(ModeOf(dir + "/keys/master.key_secret") == 0600);
  CHECK(ModeOf(dir + "/keys/worker.key_secret") == 0600);
  CHECK(ReadFile(dir + "/master.log").find("with --keys " + dir + "/keys") != std::string::npos);
}

TEST_CASE("a worker started with --keys RUN_DIR/keys serves the run again after a kill and resume",
          "[master][integration][curve]") {
  TempDir tmp("run-keys-resume");
  const std::string dir = tmp / "run";
  const std::vector<std::string> sets = {"--set", "ga.generations=6", "--set",
                                         "length_seconds=3600"};
  std::vector<std::string> first_args = {
      MasterBinary(),      "evolve",          kTinyConfig, "--run-dir", dir, "--bind",
      "tcp://127.0.0.1:*", "--local-workers", "0"};
  first_args.insert(first_args.end(), sets.begin(), sets.end());
  Process first(first_args, tmp / "first");
  const std::string endpoint = WaitForEndpoint(dir, first);
  REQUIRE_FALSE(endpoint.empty());
  const std::string master_key = ReadFile(dir + "/keys/master.key");
  // Read once, at its start, as a hand-started worker does; it stays.
  Process worker({WorkerBinary(), "--connect", endpoint, "--keys", dir + "/keys", "--threads", "1",
                  "--name", "by-hand", "--task-delay-ms", "20"},
                 tmp / "worker");
  REQUIRE(WaitFor([&] {
    return QueryRunDb(
               dir, [](RunDb& db) { return db.Generations(); }, 0) >= 1 ||
           !first.Running();
  }));
  first.Signal(SIGKILL);
  first.Wait();
  // Resumed on the same endpoint, the run keeps its keys and the worker its
  // place: before, the keys were made anew and the run waited for ever.
  const RunOutput resumed =
      RunCommand({MasterBinary(), "resume", dir, "--bind", endpoint, "--local-workers", "0"},
                 tmp / "resumed", std::chrono::seconds(60));
  INFO(resumed.Describe());
  REQUIRE(resumed.status.has_value());
  CHECK(resumed.code() == 0);
  CHECK(ReadFile(dir + "/keys/master.key") == master_key);
  worker.Signal(SIGTERM);
  worker.Wait();
}

}  // namespace
}  // namespace forage::testing
