// forage-worker's command line: a name the master would store mangled is
// refused at once, and a CPFA config's ignored nests are said.
#include <catch2/catch.hpp>
#include <string>

#include "../common/process_util.h"

namespace forage::testing {
namespace {

TEST_CASE("a worker name with commas or quotes is refused before connecting", "[worker][cli]") {
  const TempDir logs("worker-name");
  const RunOutput bad = RunCommand(
      {BinaryPath("forage-worker"), "--connect", "tcp://127.0.0.1:9", "--name", "lab,\"pc\" 1"},
      logs / "bad");
  INFO(bad.Describe());
  CHECK(bad.code() == 2);
  CHECK(bad.err.find("is not a plain name") != std::string::npos);
  // A plain name passes the check (and the worker goes on to connect: the
  // parse error would have come first).
  const RunOutput help =
      RunCommand({BinaryPath("forage-worker"), "--name", "lab-pc_1:a@b", "--help"}, logs / "help");
  CHECK(help.code() == 0);
}

TEST_CASE("a CPFA config's nests are said to be ignored", "[worker][cli]") {
  const TempDir logs("cpfa-nests");
  const RunOutput run = RunCommand(
      {BinaryPath("forage-sim"), "run", SourcePath("tests/data/tiny_evolution.textproto"), "--set",
       "algorithm=CPFA", "--trials", "1"},
      logs / "run");
  INFO(run.Describe());
  CHECK(run.code() == 0);
  CHECK(run.err.find("field 'nests': 4 is ignored: a CPFA has one nest") != std::string::npos);
}

}  // namespace
}  // namespace forage::testing
