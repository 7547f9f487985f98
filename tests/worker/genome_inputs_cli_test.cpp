// forage-sim and the genome files a user actually has: best.json's own
// usv_degrees, a genome given where the config goes, a run directory given
// as the genome or as the config, a partial genome, a genome evolved on
// another setting, and a picture converter that is missing. Each gets a
// clear word before any trial runs.
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "../common/process_util.h"

namespace forage::testing {
namespace {

const std::string kConfig = SourcePath("tests/data/tiny_evolution.textproto");

RunOutput ForageSim(std::vector<std::string> args, const std::string& path_env = "") {
  args.insert(args.begin(), BinaryPath("forage-sim"));
  if (!path_env.empty()) args.insert(args.begin(), {"/usr/bin/env", "PATH=" + path_env});
  const TempDir logs("forage-sim-logs");
  return RunCommand(args, logs / "forage-sim");
}

// Evolves the tiny config with `sets` into `run`; whether it finished.
bool Evolve(const std::string& run, const std::vector<std::string>& sets) {
  std::vector<std::string> argv = {
      BinaryPath("forage-master"), "evolve", kConfig,  "--run-dir", run,
      "--local-workers",           "1",      "--quiet"};
  for (const std::string& s : sets) argv.insert(argv.end(), {"--set", s});
  const TempDir logs("forage-master-logs");
  return RunCommand(argv, logs / "forage-master").code() == 0;
}

// A finished run of the tiny config (SPEC, 4 robots), for its best.json.
const std::string& RunDir() {
  static const TempDir dir("genome-inputs-run");
  static const std::string run = dir / "run";
  static const bool made = Evolve(run, {"robots=4"});
  REQUIRE(made);
  return run;
}

TEST_CASE("a JSON genome may give USV in degrees, as best.json writes it", "[worker][cli]") {
  const TempDir dir("genome-degrees");
  WriteFile(dir / "deg.json", R"({"pss": 0.5, "usv_degrees": 7})");
  WriteFile(dir / "rad.json", R"({"pss": 0.5, "usv": 0.12217304763960307})");
  WriteFile(dir / "both.json", R"({"usv": 0.1, "usv_degrees": 7})");
  const RunOutput deg = ForageSim({"run", kConfig, "--genome", dir / "deg.json", "--json"});
  const RunOutput rad = ForageSim({"run", kConfig, "--genome", dir / "rad.json", "--json"});
  INFO(deg.Describe());
  REQUIRE(deg.code() == 0);
  // 7 degrees is 0.12217... rad: the same trials.
  CHECK(deg.out.substr(deg.out.find("\"trials\"")) == rad.out.substr(rad.out.find("\"trials\"")));
  const RunOutput both = ForageSim({"run", kConfig, "--genome", dir / "both.json"});
  CHECK(both.code() == 2);
  CHECK(both.err.find("usv (rad) or usv_degrees, not both") != std::string::npos);
}

TEST_CASE("a partial genome runs, naming the genes that take their defaults", "[worker][cli]") {
  const TempDir dir("genome-partial");
  WriteFile(dir / "partial.textproto", "pss: 0.4 rsf: 2\n");
  const RunOutput run =
      ForageSim({"run", kConfig, "--genome", dir / "partial.textproto", "--trials", "1"});
  INFO(run.Describe());
  CHECK(run.code() == 0);
  CHECK(run.err.find("sets no prn, usv, risd, rlp, rpd; they take their defaults") !=
        std::string::npos);
  WriteFile(
      dir / "whole.json",
      R"({"pss": 0.4, "prn": 0.01, "usv": 0.3, "risd": 0.5, "rsf": 2, "rlp": 5, "rpd": 0.2})");
  const RunOutput whole =
      ForageSim({"run", kConfig, "--genome", dir / "whole.json", "--trials", "1"});
  CHECK(whole.err.find("warning") == std::string::npos);
}

TEST_CASE("a genome file or a run directory in the wrong place is named for what it is",
          "[worker][cli]") {
  const std::string best = RunDir() + "/best.json";
  const RunOutput as_config = ForageSim({"run", best});
  CHECK(as_config.code() == 2);
  CHECK(as_config.err.find("is a genome file, not an experiment config") != std::string::npos);
  const RunOutput dir_as_genome = ForageSim({"run", kConfig, "--genome", RunDir()});
  CHECK(dir_as_genome.code() == 2);
  CHECK(dir_as_genome.err.find("did you mean " + best + "?") != std::string::npos);
}

TEST_CASE("a run directory as CONFIG runs the run's own setting and genome", "[worker][cli]") {
  const RunOutput own = ForageSim({"run", RunDir(), "--trials", "1"});
  INFO(own.Describe());
  REQUIRE(own.code() == 0);
  // The run was evolved with --set robots=4; the header says the setting.
  CHECK(own.out.find("(MPFA, 4 robots, 32 targets, 180 s), 1 trial, seed 7") != std::string::npos);
  const RunOutput same = ForageSim(
      {"run", kConfig, "--set", "robots=4", "--genome", RunDir() + "/best.json", "--trials", "1"});
  CHECK(same.err.find("warning") == std::string::npos);
  CHECK(same.out.substr(same.out.find('\n')) == own.out.substr(own.out.find('\n')));
  // The file's 8 robots are not the run's 4: said, and run as asked.
  const RunOutput other =
      ForageSim({"run", kConfig, "--genome", RunDir() + "/best.json", "--trials", "1"});
  CHECK(other.code() == 0);
  CHECK(other.err.find("was evolved on another setting (robots differ)") != std::string::npos);
  CHECK(other.out.find("8 robots") != std::string::npos);
}

TEST_CASE("the ARGoS exports of a SPEC run say its counts will not carry over", "[worker][cli]") {
  const std::string note = "evolved under profile SPEC";
  CHECK(ReadFile(RunDir() + "/best.argos.xml").find(note) != std::string::npos);
  CHECK(ReadFile(RunDir() + "/best.experiment.argos").find(note) != std::string::npos);
  CHECK(ReadFile(RunDir() + "/best.experiment.argos").find("profile: CPFA_ARGOS") !=
        std::string::npos);
  const TempDir dir("argos-profile-run");
  REQUIRE(Evolve(dir / "run", {"algorithm=CPFA", "nests=1", "model.profile=CPFA_ARGOS"}));
  CHECK(ReadFile(dir / "run/best.argos.xml").find(note) == std::string::npos);
  // And the controller turns at the profile's own wheel speed.
  CHECK(ReadFile(dir / "run/best.experiment.argos").find("RobotRotationSpeed=\"8\"") !=
        std::string::npos);
}

TEST_CASE("a missing rsvg-convert is said before any trial runs", "[worker][cli]") {
  const TempDir dir("render-no-converter");
  const RunOutput run = ForageSim({"run", kConfig, "--render", dir / "arena.png"}, "/nonexistent");
  INFO(run.Describe());
  CHECK(run.code() == 2);
  CHECK(run.err.find("needs rsvg-convert") != std::string::npos);
  CHECK(run.out.empty());
}

}  // namespace
}  // namespace forage::testing
