#include "forage/worker/cli/sim_commands.h"

#include <google/protobuf/util/json_util.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "forage/common/cli.h"
#include "forage/common/decimal.h"
#include "forage/common/exit_codes.h"
#include "forage/common/output_file.h"
#include "forage/common/read_file.h"
#include "forage/proto/config_loader.h"
#include "forage/proto/convert.h"
#include "forage/proto/json_document.h"
#include "forage/proto/protocol.h"
#include "forage/sim_core/genes.h"
#include "forage/sim_core/trajectory.h"
#include "forage/sim_core/world.h"
#include "forage/worker/cli/man_pages.h"
#include "forage/worker/reports/comparison_report.h"
#include "forage/worker/reports/picture_file.h"
#include "forage/worker/reports/replay_page.h"
#include "forage/worker/reports/svg_render.h"
#include "forage/worker/reports/trajectory_file.h"
#include "forage/worker/reports/trial_summary.h"
#include "forage/worker/reports/video_file.h"
#include "forage/worker/trials/metrics_proto.h"
#include "forage/worker/trials/parallel_trials.h"

namespace forage::worker {

namespace {

// What the command line asked for (forage-sim run / bench).
struct SimOptions {
  std::string config;
  std::string genome;                // empty: the config's genome
  std::vector<std::string> genomes;  // compare: A and B
  std::vector<std::string> sets;     // --set FIELD=VALUE, in order
  int64_t trials = 0;                // 0: the config's `trials` (run) or 5 (bench)
  uint64_t seed = 0;
  bool seed_given = false;  // else the config's seed
  int threads = 0;          // 0 = one per core
  bool json = false;
  std::string out;
  std::string render;
  double render_at = -1;            // < 0: the end of the trial
  std::string trajectory;           // .npz file of trial 0's history, or empty
  double trajectory_every = 1.0;    // s between its frames
  int64_t trial = 0;                // replay: which trial of the run
  double replay_every = 0.25;       // replay: s between frames
  bool replay_every_given = false;  // else a page over kReplayPageBudget samples more sparsely
  VideoOptions video;               // replay to .mp4 / .gif
  bool reference = false;
};

bool IsNpzPath(const std::string& path) {
  return path.size() > 4 && path.compare(path.size() - 4, 4, ".npz") == 0;
}

int BadInput(const std::string& message) {
  std::cerr << "forage-sim: " << message << "\n";
  return kExitBadInput;
}

// Says which genes a genome file leaves to their defaults: a partial genome
// is legal, but a forgotten gene should not pass without a word.
void WarnGenesLeftOut(const std::string& path) {
  std::string text, error;
  if (!ReadInputFile(path, &text, &error)) return;
  const std::vector<std::string> missing = proto::GenesLeftOut(text);
  if (missing.empty()) return;
  std::string names, values;
  for (const std::string& m : missing) {
    const sim::GeneInfo& gene = sim::kGenes[sim::GeneIndex(m.c_str())];
    names += (names.empty() ? "" : ", ") + m;
    values += (values.empty() ? "" : ", ") + common::ShortestDecimal(gene.default_value);
  }
  std::cerr << "forage-sim: warning: " << path << " sets no " << names
            << "; they take their defaults (" << values << ", docs/ga.md)\n";
}

// The run config a best.json records (provenance.config), or "" when
// `path` is no such file.
std::string StoredRunConfig(const std::string& path) {
  std::string text, error;
  if (!ReadInputFile(path, &text, &error)) return "";
  pb::BestGenome best;
  google::protobuf::util::JsonParseOptions lenient;
  lenient.ignore_unknown_fields = true;
  if (!google::protobuf::util::JsonStringToMessage(text, &best, lenient).ok()) return "";
  return best.provenance().config();
}

// The setting of a config, for comparing two: what a trial runs, without
// the name, seed, trial count, genome and GA.
pb::ExperimentConfig TrialSetting(const pb::ExperimentConfig& config) {
  pb::ExperimentConfig setting = proto::WithDefaultsFilled(config);
  setting.clear_name();
  setting.clear_seed();
  setting.clear_trials();
  setting.clear_genome();
  setting.clear_ga();
  return setting;
}

// `config` with every field but `keep` cleared.
pb::ExperimentConfig OnlyField(pb::ExperimentConfig config,
                               const google::protobuf::FieldDescriptor* keep) {
  const google::protobuf::Descriptor* d = config.GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    if (d->field(i) != keep) config.GetReflection()->ClearField(&config, d->field(i));
  }
  return config;
}

// Warns when `genome_path` is a best.json of a run whose setting is not the
// one about to run: its fitness was earned there.
void WarnSettingDiffers(const std::string& genome_path, const proto::LoadedConfig& config) {
  const std::string stored = StoredRunConfig(genome_path);
  proto::LoadedConfig run;
  std::vector<proto::ConfigError> ignored;
  if (stored.empty() || !proto::LoadExperimentText(stored, genome_path, &run, &ignored)) return;
  const pb::ExperimentConfig a = TrialSetting(run.proto), b = TrialSetting(config.proto);
  if (a.SerializeAsString() == b.SerializeAsString()) return;
  std::string differ;
  const google::protobuf::Descriptor* d = a.GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    if (OnlyField(a, d->field(i)).SerializeAsString() !=
        OnlyField(b, d->field(i)).SerializeAsString()) {
      differ += (differ.empty() ? "" : ", ") + d->field(i)->name();
    }
  }
  std::cerr << "forage-sim: warning: " << genome_path << " was evolved on another setting ("
            << differ << " differ); to run the run's own, give its directory as CONFIG\n";
}

// CONFIG as a run directory: the config its best.json records, with the
// overrides; false with the problem printed.
bool LoadRunDirConfig(const SimOptions& o, proto::LoadedConfig* config) {
  const std::string best = (std::filesystem::path(o.config) / "best.json").string();
  const std::string stored = StoredRunConfig(best);
  if (stored.empty()) {
    std::cerr << "forage-sim: " << o.config
              << " is a directory but not a finished run's (no best.json with its config): give "
                 "an experiment config\n";
    return false;
  }
  std::vector<proto::ConfigError> errors;
  if (!proto::LoadExperimentText(stored, best + " (the run's config)", o.sets, config, &errors)) {
    std::cerr << proto::FormatErrors(errors);
    return false;
  }
  return true;
}

// Loads CONFIG (with its overrides) and, when given, --genome; prints every
// problem. CONFIG may be a run directory: then the run's config, and its
// best genome unless --genome says otherwise.
bool LoadInputs(const SimOptions& o, proto::LoadedConfig* config) {
  std::vector<proto::ConfigError> errors;
  std::error_code ec;
  const bool run_dir = std::filesystem::is_directory(o.config, ec);
  if (run_dir) {
    if (!LoadRunDirConfig(o, config)) return false;
  } else if (!proto::LoadExperimentFile(o.config, o.sets, config, &errors)) {
    std::cerr << proto::FormatErrors(errors);
    return false;
  }
  const std::string genome = !o.genome.empty() ? o.genome
                             : run_dir ? (std::filesystem::path(o.config) / "best.json").string()
                                       : "";
  if (!genome.empty() && !proto::LoadGenomeFile(genome, config->bounds, &config->genome, &errors)) {
    std::cerr << proto::FormatErrors(errors);
    return false;
  }
  for (const std::string& w : proto::ConfigWarnings(config->proto)) {
    std::cerr << "forage-sim: warning: " << o.config << ": " << w << "\n";
  }
  if (!o.genome.empty()) {
    WarnGenesLeftOut(o.genome);
    WarnSettingDiffers(o.genome, *config);
  }
  return true;
}

// The files a command reads, which no output of it may replace.
std::vector<std::string> InputFiles(const SimOptions& o) {
  std::vector<std::string> inputs = o.genomes;
  inputs.push_back(o.config);
  if (!o.genome.empty()) inputs.push_back(o.genome);
  return inputs;
}

// Checks --out and --render before any trial runs (and that they differ);
// false with the problem printed.
bool OutputsWritable(const SimOptions& o) {
  std::string error;
  std::vector<std::string> guarded = InputFiles(o);
  if (!o.out.empty()) {
    if (!CheckOutputPath(o.out, guarded, &error)) {
      std::cerr << "forage-sim: --out " << error << "\n";
      return false;
    }
    guarded.push_back(o.out);
  }
  if (!o.render.empty() && !CheckOutputPath(o.render, guarded, &error)) {
    std::cerr << "forage-sim: --render " << error << "\n";
    return false;
  }
  if (!o.render.empty() && !o.out.empty() && o.render == o.out) {
    std::cerr << "forage-sim: --out and --render are the same file, " << o.out << "\n";
    return false;
  }
  if (!o.trajectory.empty()) {
    if (!o.render.empty()) guarded.push_back(o.render);
    if (!CheckOutputPath(o.trajectory, guarded, &error)) {
      std::cerr << "forage-sim: --trajectory " << error << "\n";
      return false;
    }
    if (o.trajectory == o.out || o.trajectory == o.render) {
      std::cerr << "forage-sim: --trajectory is the same file as --out or --render, "
                << o.trajectory << "\n";
      return false;
    }
  }
  return true;
}

// Records trial 0 of the report's run and writes it to --trajectory; false
// with the problem printed.
bool WriteTrajectory(const SimOptions& o, const proto::LoadedConfig& config,
                     const RunReport& report) {
  const int64_t every =
      sim::FrameIntervalTicks(o.trajectory_every, config.trial.model.ticks_per_second);
  sim::Trajectory trajectory;
  std::string error;
  if (!sim::RecordTrial(config.trial, config.genome, report.trial_seeds[0], every, &trajectory,
                        &error)) {
    std::cerr << "forage-sim: " << error << "\n";
    return false;
  }
  TrajectorySource source;
  source.seed = report.seed;
  source.trial_seed = report.trial_seeds[0];
  source.genome = config.genome;
  source.fitness = trajectory.metrics.Fitness(config.trial.model.fitness_count);
  std::vector<NamedArray> arrays = SourceArrays(source);
  for (NamedArray& a : TrajectoryArrays(trajectory)) arrays.push_back(std::move(a));
  if (!WriteNpz(o.trajectory, arrays, &error)) {
    std::cerr << "forage-sim: " << error << "\n";
    return false;
  }
  std::cerr << "forage-sim: wrote " << o.trajectory << " (trial 0, " << trajectory.frame_count()
            << " frames, " << trajectory.events.size() << " pickups and deliveries)\n";
  return true;
}

// Runs `genome` on every seed; false (with the trial's error printed) when a
// trial fails.
bool RunAll(const proto::LoadedConfig& config, const sim::Genome& genome,
            const std::vector<uint64_t>& seeds, int threads, std::vector<sim::TrialMetrics>* out) {
  for (const sim::TrialResult& r : RunTrials(config.trial, genome, seeds, threads)) {
    if (!r.ok()) {
      std::cerr << "forage-sim: trial failed: " << r.error << "\n";
      return false;
    }
    out->push_back(r.metrics);
  }
  return true;
}

// The name a report gives its config: the config's own, else its file name.
std::string ReportName(const SimOptions& o, const proto::LoadedConfig& config) {
  return config.proto.name().empty() ? o.config : config.proto.name();
}

// Writes a report to --out, or to stdout.
int Emit(const SimOptions& o, const std::string& text) {
  if (!o.out.empty()) {
    std::string error;
    if (WriteOutputFile(o.out, text, &error)) return kExitOk;
    std::cerr << "forage-sim: " << error << "\n";
    return kExitRuntime;
  }
  std::cout << text;
  return kExitOk;
}

int Run(const SimOptions& o) {
  proto::LoadedConfig config;
  if (!LoadInputs(o, &config)) return kExitBadInput;
  std::string error;
  const int64_t trials = o.trials > 0 ? o.trials : config.proto.trials();
  const uint64_t seed = o.seed_given ? o.seed : config.proto.seed();
  const double render_at = o.render_at < 0 ? config.trial.length_seconds : o.render_at;
  if (o.render.empty() && o.render_at >= 0) {
    return BadInput("--render-at needs --render FILE, the picture to draw");
  }
  if (!o.render.empty() && !IsPictureFormat(o.render)) {
    return BadInput("--render " + o.render + ": the picture must be .svg, .png or .pdf");
  }
  if (std::string why; !o.render.empty() && !PictureConverterFound(o.render, &why)) {
    return BadInput("--render " + why);
  }
  if (render_at > config.trial.length_seconds) {
    return BadInput("--render-at " + common::ShortestDecimal(o.render_at) +
                    " is beyond the end of the trial (" +
                    common::ShortestDecimal(config.trial.length_seconds) + " s)");
  }
  if (!o.trajectory.empty() && !IsNpzPath(o.trajectory)) {
    return BadInput("--trajectory " + o.trajectory +
                    ": the file must be .npz (numpy.load reads it)");
  }
  const int tps = config.trial.model.ticks_per_second;
  if (sim::FrameIntervalTicks(o.trajectory_every, tps) == 0) {
    return BadInput("--trajectory-every " + common::ShortestDecimal(o.trajectory_every) +
                    " is shorter than one tick (" + common::ShortestDecimal(1.0 / tps) + " s)");
  }
  if (!OutputsWritable(o)) return kExitBadInput;

  RunReport report;
  report.build_id = proto::BuildId();
  report.setting = SettingAsRun(config.proto, trials, seed);
  report.genome = proto::FromGenome(config.genome);
  report.config_name = ReportName(o, config);
  report.algorithm = AlgorithmName(config.trial);
  report.seed = seed;
  report.trial_seeds = EvaluationSeeds(seed, trials);
  if (!RunAll(config, config.genome, report.trial_seeds, o.threads, &report.trials)) {
    return kExitRuntime;
  }
  if (const int code = Emit(o, o.json ? FormatReportJson(report) : FormatReportText(report));
      code != kExitOk) {
    return code;
  }
  if (!o.trajectory.empty() && !WriteTrajectory(o, config, report)) return kExitRuntime;

  if (!o.render.empty()) {
    std::unique_ptr<sim::World> world =
        sim::World::Create(config.trial, config.genome, report.trial_seeds[0], &error);
    if (!world) {
      std::cerr << "forage-sim: " << error << "\n";
      return kExitRuntime;
    }
    const std::string svg =
        RenderArenaSvg(*world, config.trial.model.arena_size, render_at,
                       report.config_name + " (" + report.algorithm + ", trial 0)");
    if (!WritePicture(svg, o.render, &error)) {
      std::cerr << "forage-sim: " << error << "\n";
      return kExitRuntime;
    }
    std::cerr << "forage-sim: wrote " << o.render << " (trial 0 at " << world->seconds() << " s)\n";
  }
  return kExitOk;
}

int Compare(const SimOptions& o) {
  if (o.genomes.size() != 2) {
    return BadInput("compare takes exactly two --genome files, A and B (got " +
                    std::to_string(o.genomes.size()) + ")");
  }
  proto::LoadedConfig config;
  if (!LoadInputs(o, &config)) return kExitBadInput;
  const int64_t trials = o.trials > 0 ? o.trials : 32;
  if (trials < 2)
    return BadInput("compare needs at least 2 trials (--trials " + std::to_string(trials) + ")");
  if (!OutputsWritable(o)) return kExitBadInput;
  const uint64_t seed = o.seed_given ? o.seed : config.proto.seed();
  const std::vector<uint64_t> seeds = EvaluationSeeds(seed, trials);
  ComparedRun runs[2];
  for (int i = 0; i < 2; ++i) {
    std::vector<proto::ConfigError> errors;
    sim::Genome genome;
    if (!proto::LoadGenomeFile(o.genomes[i], config.bounds, &genome, &errors)) {
      std::cerr << proto::FormatErrors(errors);
      return kExitBadInput;
    }
    WarnGenesLeftOut(o.genomes[i]);
    runs[i].source = o.genomes[i];
    runs[i].genome = proto::FromGenome(genome);
    if (!RunAll(config, genome, seeds, o.threads, &runs[i].trials)) return kExitRuntime;
  }
  pb::ComparisonReport report =
      MakeComparisonReport(runs[0], runs[1], seeds, config.trial.model.fitness_count);
  report.set_build_id(proto::BuildId());
  report.set_config(ReportName(o, config));
  report.set_algorithm(AlgorithmName(config.trial));
  report.set_seed(seed);
  *report.mutable_setting() = proto::WithDefaultsFilled(SettingAsRun(config.proto, trials, seed));
  return Emit(o, o.json ? proto::ToJsonDocument(report) : FormatComparisonText(report));
}

// What a replay page's side panel says of the trial `o` asks for.
ReplayInfo ReplayInfoOf(const SimOptions& o, const proto::LoadedConfig& config) {
  const uint64_t seed = o.seed_given ? o.seed : config.proto.seed();
  ReplayInfo info;
  info.title = ReportName(o, config) + " (" + AlgorithmName(config.trial) + ", trial " +
               std::to_string(o.trial) + ")";
  info.config_text = config.text;
  info.build_id = proto::BuildId();
  info.algorithm = AlgorithmName(config.trial);
  info.profile = pb::ModelProfile_Name(config.proto.model().profile());
  info.seed = seed;
  info.trial = static_cast<int32_t>(o.trial);
  info.trial_seed = EvaluationSeeds(seed, o.trial + 1).back();
  info.genome = config.genome;
  info.fitness_noun = sim::FitnessCountNoun(config.trial.model.fitness_count);
  info.robot_radius = config.trial.model.robot_radius;
  return info;
}

// Checks replay's --out, --every, --fps and --speed; 0, or the exit code
// with the problem printed.
int CheckReplayOptions(const SimOptions& o, const proto::LoadedConfig& config) {
  const std::string& out = o.out;
  const bool html = out.size() > 5 && out.compare(out.size() - 5, 5, ".html") == 0;
  if (!html && !IsVideoPath(out)) {
    return BadInput("--out " + out + ": a replay is an .html page, or an .mp4 or .gif video");
  }
  const int tps = config.trial.model.ticks_per_second;
  const double every = html ? o.replay_every : VideoFrameSeconds(o.video);
  if (sim::FrameIntervalTicks(every, tps) == 0) {
    return BadInput((html ? "--every " : "--speed / --fps: ") + common::ShortestDecimal(every) +
                    " s between frames is shorter than one tick (" +
                    common::ShortestDecimal(1.0 / tps) + " s)");
  }
  return OutputsWritable(o) ? 0 : kExitBadInput;
}

// forage-sim replay: one trial as a self-contained HTML page, or a video.
// A replay page larger than this, with the default frame interval, is
// recorded again with frames twice as far apart (events stay exact).
constexpr size_t kReplayPageBudget = 5'000'000;

// Records the trial `info` names every `every` ticks; false with the problem printed.
bool RecordReplay(const proto::LoadedConfig& config, const ReplayInfo& info, int64_t every,
                  sim::Trajectory* trajectory) {
  std::string error;
  if (sim::RecordTrial(config.trial, config.genome, info.trial_seed, every, trajectory, &error)) {
    return true;
  }
  std::cerr << "forage-sim: " << error << "\n";
  return false;
}

int Replay(const SimOptions& o) {
  proto::LoadedConfig config;
  if (!LoadInputs(o, &config)) return kExitBadInput;
  if (const int code = CheckReplayOptions(o, config); code != 0) return code;
  const bool video = IsVideoPath(o.out);
  ReplayInfo info = ReplayInfoOf(o, config);
  const double tick = 1.0 / config.trial.model.ticks_per_second;
  int64_t every = sim::FrameIntervalTicks(video ? VideoFrameSeconds(o.video) : o.replay_every,
                                          config.trial.model.ticks_per_second);
  sim::Trajectory trajectory;
  std::string error, html;
  if (!RecordReplay(config, info, every, &trajectory)) return kExitRuntime;
  info.fitness = trajectory.metrics.Fitness(config.trial.model.fitness_count);
  VideoOptions video_options = o.video;
  video_options.title = info.title;
  bool ok = true;
  if (video) {
    info.frame_seconds = static_cast<double>(every) * tick;
    ok = WriteVideo(trajectory, video_options, o.out, &error);
  } else {
    for (;;) {
      info.frame_seconds = static_cast<double>(every) * tick;
      ok = ReplayHtml(trajectory, info, &html, &error);
      if (!ok || o.replay_every_given || html.size() <= kReplayPageBudget ||
          trajectory.frame_count() < 3) {
        break;
      }
      every *= 2;
      if (!RecordReplay(config, info, every, &trajectory)) return kExitRuntime;
    }
    ok = ok && WriteOutputFile(o.out, html, &error);
  }
  if (!ok) {
    std::cerr << "forage-sim: " << error << "\n";
    return kExitRuntime;
  }
  std::cerr << "forage-sim: wrote " << o.out << " (trial " << o.trial << ", "
            << trajectory.frame_count() << " frames every " << info.frame_seconds << " s, "
            << trajectory.metrics.deliveries << " deliveries, "
            << common::ShortestDecimal(
                   std::round(static_cast<double>(std::filesystem::file_size(o.out)) / 1e5) / 10)
            << " MB)\n";
  return kExitOk;
}

double PeakRssMegabytes() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

int Bench(const SimOptions& o) {
  proto::LoadedConfig config;
  if (!LoadInputs(o, &config)) return kExitBadInput;
  std::string error;
  const int64_t trials = o.trials > 0 ? o.trials : 5;
  const uint64_t seed = o.seed_given ? o.seed : config.proto.seed();
  const std::vector<uint64_t> seeds = EvaluationSeeds(seed, trials);
  const double baseline_mb = PeakRssMegabytes();
  int64_t robot_ticks = 0;
  int64_t deliveries = 0;
  const auto start = std::chrono::steady_clock::now();
  const sim::Stepper stepper = o.reference ? sim::Stepper::kReference : sim::Stepper::kFast;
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
              o.config.c_str(), AlgorithmName(config.trial).c_str(), config.trial.robots,
              config.trial.targets, config.trial.length_seconds, static_cast<long long>(trials),
              stepper == sim::Stepper::kFast ? "fast" : "reference");
  std::printf("robot-ticks per second: %.3e\n", static_cast<double>(robot_ticks) / seconds);
  std::printf("trials per second: %.2f\n", static_cast<double>(trials) / seconds);
  std::printf("mean deliveries per trial: %.1f\n",
              static_cast<double>(deliveries) / static_cast<double>(trials));
  std::printf("peak memory: %.1f MB (process), %.1f MB before the trials, %.1f MB for trials\n",
              peak_mb, baseline_mb, peak_mb - baseline_mb);
  return kExitOk;
}

// The options both commands take.
constexpr char kGenomeFormats[] =
    "a text proto of forage.pb.Genome, JSON such as an exported best.json, or an ARGoS "
    "experiment file (or best.argos.xml), whose first <CPFA>/<MPFA> element is read";

// --genome of run and bench: one genome instead of the config's.
void AddGenomeOption(CLI::App* cmd, std::string* genome) {
  cmd->add_option("--genome", *genome,
                  std::string("Genome to run instead of the config's: ") + kGenomeFormats)
      ->default_str("the config's genome");
}

// CONFIG, --set and --seed: the setting every command runs.
void AddSettingOptions(CLI::App* cmd, SimOptions* o) {
  cmd->add_option("CONFIG", o->config, "Experiment config (text proto; see docs/config.md)")
      ->required();
  CLI::Option* set = cmd->add_option("--set", o->sets,
                                     "Override a config field, FIELD=VALUE (repeatable), e.g. "
                                     "--set robots=32 --set model.robot_radius=0.1")
                         ->default_str("none");
  cli::SetCompletionWords(set, proto::OverrideCompletions());
  cli::AddOptionalUint(cmd, "--seed", &o->seed, &o->seed_given,
                       "Seed of the trials' placements and behaviour: trial i of seed S always "
                       "sees the same targets")
      ->default_str("the config's seed");
}

void AddTrialOptions(CLI::App* cmd, SimOptions* o, const std::string& trials_default) {
  AddSettingOptions(cmd, o);
  cmd->add_option("--trials", o->trials, "Number of trials")
      ->check(cli::UnsignedDecimal())
      ->check(CLI::Range(int64_t{1}, int64_t{proto::kMaxTrialsPerTask}))  // as the config's trials
      ->default_str(trials_default);
}

// The replay command, parsed into *o.
CLI::App* AddReplayCommand(CLI::App& app, SimOptions* o) {
  CLI::App* replay = cli::AddCommand(
      app, "replay",
      "Write one trial as a self-contained HTML page that animates it: robots coloured by "
      "state, targets, nests, pheromone waypoints, a clock and counters, with play, speed, "
      "step and a scrub bar; or, to FILE.mp4 / FILE.gif, a video of the PNG renderer's "
      "pictures (docs/outputs.md, Replays)");
  AddSettingOptions(replay, o);
  AddGenomeOption(replay, &o->genome);
  replay->add_option("--trial", o->trial, "Which trial of the run to replay (its seed as run's)")
      ->check(CLI::Range(int64_t{0}, int64_t{proto::kMaxTrialsPerTask - 1}));
  replay
      ->add_option("--every", o->replay_every,
                   "Time between recorded frames, s (at least one tick); the page "
                   "interpolates between them, and every pickup and delivery shows at its "
                   "own tick. Unless given, a page over 5 MB is recorded again with frames "
                   "twice as far apart")
      ->check(CLI::Range(0.0, 1e7));
  replay->add_option("--fps", o->video.frames_per_second, "Frames per second of a video")
      ->check(CLI::Range(1.0, 120.0));
  replay
      ->add_option("--speed", o->video.speed_up,
                   "Simulated seconds per second of a video (its frames are --speed / --fps "
                   "s apart)")
      ->check(CLI::Range(0.01, 1e6));
  replay
      ->add_option("--out", o->out,
                   "The replay to write: FILE.html (an animated page), or FILE.mp4 / FILE.gif "
                   "(a video of the PNG renderer's pictures, through ffmpeg)")
      ->required();
  return replay;
}

}  // namespace

int ForageSimMain(int argc, char** argv) {
  SimOptions o;
  std::unique_ptr<CLI::App> app = cli::NewApp(
      "forage-sim",
      "forage-sim: runs, renders and benchmarks trials of one experiment config locally, "
      "without a master.",
      "forage-sim " + proto::BuildId(), SimManSections());
  app->require_subcommand(1);
  CLI::App* run = cli::AddCommand(
      *app, "run",
      "Simulate trials of the config's genome (or --genome) on all cores and print each "
      "trial's metrics and their mean and sd");
  AddTrialOptions(run, &o, "the config's trials (8)");
  AddGenomeOption(run, &o.genome);
  run->add_option("--threads", o.threads, "Simulation threads; 0 = one per core")
      ->check(CLI::Range(0, 4096));
  run->add_flag("--json", o.json,
                "Print everything as JSON, per-robot, per-nest and per-minute figures included");
  run->add_option("--out", o.out, "Write the report to this file instead of stdout")
      ->default_str("stdout");
  run->add_option("--render", o.render,
                  "Also draw trial 0 into this file, SVG, PNG or PDF by its extension: nests, "
                  "targets left, robots with their recent paths, pheromone waypoints, a legend "
                  "and a scale bar")
      ->default_str("none");
  run->add_option("--render-at", o.render_at, "Draw the picture at this time of the trial, s")
      ->check(CLI::Range(0.0, 1e7))
      ->default_str("the end of the trial");
  run->add_option("--trajectory", o.trajectory,
                  "Also record trial 0's history into this .npz file (numpy.load reads it; "
                  "the arrays of the Python module's forage.record, docs/outputs.md): every "
                  "robot's pose and state per frame, targets, pheromone waypoints, deliveries "
                  "per nest, and every pickup and delivery at its tick")
      ->default_str("none");
  run->add_option("--trajectory-every", o.trajectory_every,
                  "Time between the trajectory's frames, s (at least one tick)")
      ->check(CLI::Range(0.0, 1e7));
  CLI::App* bench = cli::AddCommand(
      *app, "bench",
      "Run trials on one thread and print robot-ticks per second, trials per second and "
      "peak memory");
  AddTrialOptions(bench, &o, "5");
  AddGenomeOption(bench, &o.genome);
  bench->add_flag("--reference", o.reference,
                  "Use the reference stepper (the straightforward one the fast stepper is "
                  "tested against) instead of the fast one");
  CLI::App* compare = cli::AddCommand(
      *app, "compare",
      "Run two genomes on the same trials (the same targets and start poses for both) and "
      "print each one's fitness count (deliveries or pickups, as model.fitness_count says), "
      "the difference A - B with its 95 % CI, a paired t-test and a Wilcoxon signed-rank "
      "test");
  AddTrialOptions(compare, &o, "32");
  compare
      ->add_option("--genome", o.genomes,
                   std::string("A genome to compare; give it twice, A then B: ") + kGenomeFormats)
      ->required()
      ->expected(1)
      ->take_all();
  compare->add_option("--threads", o.threads, "Simulation threads; 0 = one per core")
      ->check(CLI::Range(0, 4096));
  compare->add_flag("--json", o.json, "Print the comparison as JSON (docs/outputs.md)");
  compare->add_option("--out", o.out, "Write the comparison to this file instead of stdout")
      ->default_str("stdout");
  CLI::App* replay = AddReplayCommand(*app, &o);
  if (const int code = cli::Parse(*app, argc, argv); code >= 0) return code;
  try {
    if (compare->parsed()) return Compare(o);
    if (replay->parsed()) {
      o.replay_every_given = replay->get_option("--every")->count() > 0;
      return Replay(o);
    }
    return run->parsed() ? Run(o) : Bench(o);
  } catch (const std::exception& e) {
    std::cerr << "forage-sim: " << e.what() << "\n";
    return kExitRuntime;
  }
}

}  // namespace forage::worker
