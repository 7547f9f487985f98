#include "forage/worker/sim_commands.h"

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "forage/proto/config_loader.h"
#include "forage/proto/flags.h"
#include "forage/proto/protocol.h"
#include "forage/sim_core/world.h"
#include "forage/worker/parallel_trials.h"
#include "forage/worker/svg_render.h"
#include "forage/worker/trial_summary.h"

namespace forage::worker {

namespace {

using proto::kExitBadInput;
using proto::kExitOk;
using proto::kExitRuntime;

const char kUsage[] =
    "usage:\n"
    "  forage-sim --version\n"
    "  forage-sim run CONFIG [--genome FILE] [--trials N] [--seed S] [--threads N] [--json]\n"
    "                        [--out FILE] [--render FILE.svg] [--render-at SECONDS]\n"
    "  forage-sim bench CONFIG [--genome FILE] [--trials N] [--seed S] [--reference]\n";

int BadInput(const std::string& message) {
  std::cerr << "forage-sim: " << message << "\n" << kUsage;
  return kExitBadInput;
}

// Loads CONFIG and, when given, --genome; prints every problem.
bool LoadInputs(const proto::Flags& flags, proto::LoadedConfig* config) {
  std::vector<proto::ConfigError> errors;
  if (!proto::LoadExperimentFile(flags.positional()[1], config, &errors)) {
    std::cerr << proto::FormatErrors(errors);
    return false;
  }
  if (flags.Has("genome") &&
      !proto::LoadGenomeFile(flags.Get("genome"), config->bounds, &config->genome, &errors)) {
    std::cerr << proto::FormatErrors(errors);
    return false;
  }
  return true;
}

std::vector<uint64_t> EvaluationSeeds(uint64_t seed, int64_t trials) {
  std::vector<uint64_t> seeds;
  for (int64_t i = 0; i < trials; ++i) {
    seeds.push_back(sim::TrialSeed(seed, sim::kEvaluationSeedDomain, static_cast<uint64_t>(i)));
  }
  return seeds;
}

std::string AlgorithmName(const sim::TrialConfig& trial) {
  return trial.algorithm == sim::Algorithm::kCpfa ? "CPFA" : "MPFA";
}

bool WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) {
    std::cerr << "forage-sim: cannot write " << path << "\n";
    return false;
  }
  return true;
}

int Run(const proto::Flags& flags) {
  proto::LoadedConfig config;
  if (!LoadInputs(flags, &config)) return kExitBadInput;
  std::string error;
  int64_t trials = 0, threads = 0;
  uint64_t seed = 0;
  double render_at = 0.0;
  if (!flags.GetInt("trials", config.proto.trials(), &trials, &error) ||
      !flags.GetInt("threads", 0, &threads, &error) ||
      !flags.GetUint("seed", config.proto.seed(), &seed, &error) ||
      !flags.GetDouble("render-at", config.trial.length_seconds, &render_at, &error)) {
    return BadInput(error);
  }
  if (trials < 1 || trials > 1000000) return BadInput("--trials must be within [1, 1000000]");
  if (threads < 0 || threads > 4096) return BadInput("--threads must be within [0, 4096]");
  if (render_at < 0) return BadInput("--render-at must be >= 0");

  RunReport report;
  report.config_name = config.proto.name().empty() ? flags.positional()[1] : config.proto.name();
  report.algorithm = AlgorithmName(config.trial);
  report.seed = seed;
  report.trial_seeds = EvaluationSeeds(seed, trials);
  const std::vector<sim::TrialResult> results =
      RunTrials(config.trial, config.genome, report.trial_seeds, static_cast<int>(threads));
  for (const sim::TrialResult& r : results) {
    if (!r.ok()) {
      std::cerr << "forage-sim: trial failed: " << r.error << "\n";
      return kExitRuntime;
    }
    report.trials.push_back(r.metrics);
  }
  const std::string text = flags.Has("json") ? FormatReportJson(report) : FormatReportText(report);
  if (flags.Has("out")) {
    if (!WriteFile(flags.Get("out"), text)) return kExitRuntime;
  } else {
    std::cout << text;
  }

  if (flags.Has("render")) {
    std::unique_ptr<sim::World> world =
        sim::World::Create(config.trial, config.genome, report.trial_seeds[0], &error);
    if (!world) {
      std::cerr << "forage-sim: " << error << "\n";
      return kExitRuntime;
    }
    const std::string svg =
        RenderArenaSvg(*world, config.trial.model.arena_size, render_at,
                       report.config_name + " (" + report.algorithm + ", trial 0)");
    if (!WriteFile(flags.Get("render"), svg)) return kExitRuntime;
    std::cerr << "forage-sim: wrote " << flags.Get("render") << " (trial 0 at " << world->seconds()
              << " s)\n";
  }
  return kExitOk;
}

double PeakRssMegabytes() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

int Bench(const proto::Flags& flags) {
  proto::LoadedConfig config;
  if (!LoadInputs(flags, &config)) return kExitBadInput;
  std::string error;
  int64_t trials = 0;
  uint64_t seed = 0;
  if (!flags.GetInt("trials", 5, &trials, &error) ||
      !flags.GetUint("seed", config.proto.seed(), &seed, &error)) {
    return BadInput(error);
  }
  if (trials < 1 || trials > 100000) return BadInput("--trials must be within [1, 100000]");
  const std::vector<uint64_t> seeds = EvaluationSeeds(seed, trials);
  const double baseline_mb = PeakRssMegabytes();
  int64_t robot_ticks = 0;
  int64_t deliveries = 0;
  const auto start = std::chrono::steady_clock::now();
  const sim::Stepper stepper =
      flags.Has("reference") ? sim::Stepper::kReference : sim::Stepper::kFast;
  for (uint64_t s : seeds) {
    std::unique_ptr<sim::World> world =
        sim::World::Create(config.trial, config.genome, s, &error, stepper);
    if (!world) {
      std::cerr << "forage-sim: " << error << "\n";
      return kExitRuntime;
    }
    world->RunToEnd();
    robot_ticks += world->total_ticks() * world->robot_count();
    deliveries += world->Metrics().deliveries;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double peak_mb = PeakRssMegabytes();
  std::printf("bench %s (%s, %d robots, %d targets, %.0f s): %lld trials on 1 thread, %s stepper\n",
              flags.positional()[1].c_str(), AlgorithmName(config.trial).c_str(),
              config.trial.robots, config.trial.targets, config.trial.length_seconds,
              static_cast<long long>(trials),
              stepper == sim::Stepper::kFast ? "fast" : "reference");
  std::printf("robot-ticks per second: %.3e\n", static_cast<double>(robot_ticks) / seconds);
  std::printf("trials per second: %.2f\n", static_cast<double>(trials) / seconds);
  std::printf("mean deliveries per trial: %.1f\n",
              static_cast<double>(deliveries) / static_cast<double>(trials));
  std::printf("peak memory: %.1f MB (process), %.1f MB before the trials, %.1f MB for trials\n",
              peak_mb, baseline_mb, peak_mb - baseline_mb);
  return kExitOk;
}

}  // namespace

int ForageSimMain(int argc, char** argv) {
  if (argc < 2) return BadInput("missing command");
  const std::string command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    std::cout << kUsage;
    return kExitOk;
  }
  if (command == "--version" || command == "version") {
    std::cout << "forage-sim " << proto::BuildId() << "\n";
    return kExitOk;
  }
  proto::Flags flags;
  flags.Value("genome");
  flags.Value("trials");
  flags.Value("seed");
  if (command == "run") {
    flags.Value("threads");
    flags.Value("out");
    flags.Value("render");
    flags.Value("render-at");
    flags.Switch("json");
  } else if (command == "bench") {
    flags.Switch("reference");
  } else {
    return BadInput("unknown command '" + command + "'");
  }
  std::string error;
  if (!flags.Parse(argc, argv, 1, &error)) return BadInput(error);
  if (flags.positional().size() != 2) return BadInput(command + " takes exactly one CONFIG");
  return command == "run" ? Run(flags) : Bench(flags);
}

}  // namespace forage::worker
