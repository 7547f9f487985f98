#include "forage/master/cli/master_commands.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include "forage/common/cli.h"
#include "forage/common/exit_codes.h"
#include "forage/common/output_file.h"
#include "forage/common/utc_time.h"
#include "forage/master/dispatch/dispatcher.h"
#include "forage/master/dispatch/local_workers.h"
#include "forage/master/dispatch/worker_keys.h"
#include "forage/master/output/console_progress.h"
#include "forage/master/output/exporters.h"
#include "forage/master/output/progress_log.h"
#include "forage/master/output/run_report.h"
#include "forage/master/output/terminal.h"
#include "forage/master/run/evolution.h"
#include "forage/master/run/run_verify.h"
#include "forage/master/store/run_lock.h"
#include "forage/master/store/run_store.h"
#include "forage/proto/config_loader.h"
#include "forage/proto/convert.h"
#include "forage/proto/protocol.h"
#include "man_page.h"
#include "open_run.h"
#include "report_command.h"
#include "run_session.h"
#include "status_command.h"

namespace forage::master {

namespace {

struct EvolveOptions {
  std::string config;
  std::string run_dir;
  std::vector<std::string> sets;
  uint64_t seed = 0;
  bool seed_given = false;
  SessionOptions session;
};

int Evolve(EvolveOptions o) {
  const std::string& config_path = o.config;
  const std::string& dir = o.run_dir;
  proto::LoadedConfig config;
  std::vector<proto::ConfigError> errors;
  // --seed is the last override: the stored config then says the run's seed
  // (it used to keep the file's, so re-running the stored config gave another run).
  std::vector<std::string> sets = o.sets;
  if (o.seed_given) sets.push_back("seed=" + std::to_string(o.seed));
  if (!proto::LoadExperimentFile(config_path, sets, &config, &errors)) {
    std::cerr << proto::FormatErrors(errors);
    return kExitBadInput;
  }
  for (const std::string& w : proto::ConfigWarnings(config.proto)) {
    std::cerr << "forage-master: warning: " << config_path << ": " << w << "\n";
  }
  if (!ResultsFit(config.proto, o.session) || !SecureEnough(o.session)) return kExitBadInput;
  std::string error;
  const std::string& text = config.text;
  const uint64_t seed = config.proto.seed();
  ResolveSession(&o.session);
  const SessionOptions& session = o.session;
  RunInfo info;
  info.config_name = config_path;
  info.config_text = text;
  info.seed = seed;
  info.build_id = proto::BuildId();
  info.run_id = RunIdOf(text, seed, info.build_id);
  info.created_utc = NowUtc();
  info.fitness_count = ParamsFromConfig(config.proto).fitness_count;
  std::unique_ptr<RunStore> store = RunStore::Create(dir, info, &error);
  if (!store) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitBadInput;
  }
  // Taken after Create, which refuses a directory holding a run without
  // touching it; a master that got there first holds the lock.
  std::unique_ptr<RunDirLock> lock = RunDirLock::Acquire(dir, &error);
  bool started = false;
  int code = kExitBadInput;
  if (lock) {
    code = RunSession(*store, dir, config, session).Run(&started);
  } else {
    std::cerr << "forage-master: " << error << "\n";
  }
  if (!started) {
    // Nothing was evaluated: leave no run behind, so that the same command,
    // corrected, can be given again.
    std::error_code ec;
    std::filesystem::remove(std::filesystem::path(dir) / "endpoint", ec);
    if (lock) std::filesystem::remove(std::filesystem::path(dir) / "lock", ec);
    if (!RunStore::DiscardUnstarted(std::move(store), &error)) {
      std::cerr << "forage-master: " << error << "\n";
    }
  }
  return code;
}

// Opens DIR's store and its config; prints the problem and returns false.
// Verifies the whole store; prints what is wrong and returns false.
bool Verified(RunStore& store, const proto::LoadedConfig& config, const std::string& dir) {
  VerifyReport report;
  std::string error;
  if (!VerifyRun(store, config.proto, &report, &error)) {
    std::cerr << "forage-master: " << error << "\n";
    return false;
  }
  if (report.ok()) return true;
  std::cerr << "forage-master: " << store.path() << " fails its integrity check ("
            << report.problems.size() << " problem(s)):\n";
  for (size_t i = 0; i < report.problems.size() && i < 10; ++i) {
    std::cerr << "  " << report.problems[i] << "\n";
  }
  std::cerr << "The run cannot be trusted as stored; `forage-master verify " << dir
            << "` lists every problem.\n";
  return false;
}

int Keygen(const std::string& dir) {
  std::string error;
  if (!WriteKeyDirectory(dir, &error)) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitBadInput;
  }
  std::cout << "wrote " << dir << "/master.key, master.key_secret, worker.key, worker.key_secret "
            << "and authorized_workers\n"
            << "master:  forage-master evolve CONFIG --run-dir RUN --bind tcp://0.0.0.0:5555 "
               "--keys "
            << dir << "\nworkers: forage-worker --connect tcp://MASTER:5555 --keys " << dir
            << "\nKeep the *.key_secret files private; a worker needs worker.key_secret and "
               "master.key only.\n";
  return kExitOk;
}

int Verify(const std::string& dir) {
  std::unique_ptr<RunStore> store;
  proto::LoadedConfig config;
  if (!OpenRun(dir, /*read_only=*/true, &store, &config)) return kExitBadInput;
  VerifyReport report;
  std::string error;
  if (!VerifyRun(*store, config.proto, &report, &error)) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitRuntime;
  }
  // A problem found by a reader of the store names it already.
  const std::string prefix = store->path() + ": ";
  for (const std::string& p : report.problems) {
    std::cout << (p.rfind(prefix, 0) == 0 ? p : prefix + p) << "\n";
  }
  if (!report.ok()) {
    std::cout << report.problems.size() << " problem(s) in " << report.evaluations
              << " evaluations, " << report.generations << " generations and " << report.validations
              << " validations\n";
    return kExitRuntime;
  }
  std::cout << store->path() << ": " << report.evaluations << " evaluations, " << report.generations
            << " generations and " << report.validations << " validations verified: "
            << (report.has_digests ? "every row matches its digest, and "
                                   : "(a version 1 store: no digests to check) ")
            << "every fitness, seed, statistic and checkpoint agrees with what it comes from\n";
  return kExitOk;
}

struct ResumeOptions {
  std::string run_dir;
  bool allow_other_build = false;
  SessionOptions session;
};

int Resume(ResumeOptions o) {
  const std::string& dir = o.run_dir;
  // Locked before the store is opened, so that nothing changes it meanwhile;
  // a directory that turns out to hold no run is left as it was.
  const std::filesystem::path lock_file = std::filesystem::path(dir) / "lock";
  const bool had_lock_file = std::filesystem::exists(lock_file);
  std::unique_ptr<RunDirLock> lock;
  if (std::filesystem::exists(std::filesystem::path(dir) / "run.db")) {
    std::string lock_error;
    lock = RunDirLock::Acquire(dir, &lock_error);
    if (!lock) {
      std::cerr << "forage-master: " << lock_error << "\n";
      return kExitBadInput;
    }
  }
  // Every check on a read-only open first: a refused resume leaves the store
  // exactly as it was (opening it to write upgrades an older schema).
  std::unique_ptr<RunStore> store;
  proto::LoadedConfig config;
  if (!OpenRun(dir, /*read_only=*/true, &store, &config)) {
    std::error_code ec;
    if (lock && !had_lock_file) std::filesystem::remove(lock_file, ec);
    return kExitBadInput;
  }
  if (store->info().build_id != proto::BuildId() && !o.allow_other_build) {
    std::cerr << "forage-master: " << dir << " was started by build " << store->info().build_id
              << ", this is build " << proto::BuildId()
              << "; results would not match an undisturbed run (use --allow-other-build to "
                 "continue anyway)\n";
    return kExitBadInput;
  }
  if (!Verified(*store, config, dir)) return kExitRuntime;
  for (const std::string& w : proto::ConfigWarnings(config.proto)) {
    std::cerr << "forage-master: warning: the config of " << dir << ": " << w << "\n";
  }
  if (!ResultsFit(config.proto, o.session) || !SecureEnough(o.session)) return kExitBadInput;
  store.reset();
  if (!OpenRun(dir, /*read_only=*/false, &store, &config)) return kExitRuntime;
  std::string error;
  if (!store->RecordOtherBuild(proto::BuildId(), &error)) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitRuntime;
  }
  ResolveSession(&o.session);
  bool started = false;
  return RunSession(*store, dir, config, o.session).Run(&started);
}

struct ExportOptions {
  std::string run_dir;
  std::string format;
  std::string argos_element = "CPFA";
  bool argos_element_given = false;
  std::string out;
};

int ExportCommand(const ExportOptions& o) {
  ExportFormat format;
  if (!ParseExportFormat(o.format, &format)) {  // CLI11 checked it already
    std::cerr << "forage-master: --format must be json, csv, argos, argos-experiment, "
                 "evaluations or trials\n";
    return kExitBadInput;
  }
  if (o.argos_element_given && format != ExportFormat::kArgos) {
    std::cerr << "forage-master: --argos-element applies to --format argos only (not " << o.format
              << ")\n";
    return kExitBadInput;
  }
  ExportStyle style;
  style.argos_element =
      o.argos_element == "MPFA" ? ArgosElement::kIantMpfa : ArgosElement::kCpfaArgos;
  std::string error;
  if (!o.out.empty() && !CheckOutputPath(o.out, RunOwnFiles(o.run_dir), &error)) {
    std::cerr << "forage-master: --out " << error << "\n";
    return kExitBadInput;
  }
  std::unique_ptr<RunStore> store;
  proto::LoadedConfig config;
  if (!OpenRun(o.run_dir, /*read_only=*/true, &store, &config)) return kExitBadInput;
  // What is verified is what is exported, even while the run goes on.
  const RunStore::Snapshot snapshot(*store);
  if (!Verified(*store, config, o.run_dir)) return kExitRuntime;
  std::string text;
  if (!Export(*store, format, style, &text, &error)) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitRuntime;
  }
  if (!o.out.empty()) {
    if (!WriteOutputFile(o.out, text, &error)) {
      std::cerr << "forage-master: " << error << "\n";
      return kExitRuntime;
    }
  } else {
    std::cout << text;
  }
  return kExitOk;
}

// The evolve command, parsed into *o.
CLI::App* AddEvolveCommand(CLI::App& app, EvolveOptions* o) {
  CLI::App* evolve_cmd = cli::AddCommand(
      app, "evolve",
      "Start an evolution of CONFIG in a new run directory, with local workers by default; "
      "writes best.json, best.argos.xml, best.experiment.argos and history.csv there when it "
      "finishes");
  evolve_cmd->add_option("CONFIG", o->config, "Experiment config (text proto)")->required();
  evolve_cmd->add_option("--run-dir", o->run_dir, "New run directory (refused if it holds a run)")
      ->required()
      ->check(CLI::Validator(
          [](std::string& dir) { return dir.empty() ? std::string("is empty") : std::string(); },
          "DIR"));
  cli::SetCompletionWords(
      evolve_cmd
          ->add_option("--set", o->sets,
                       "Override a config field, FIELD=VALUE (repeatable), e.g. --set "
                       "ga.population=20; the run stores the config with the overrides")
          ->default_str("none"),
      proto::OverrideCompletions());
  cli::AddOptionalUint(evolve_cmd, "--seed", &o->seed, &o->seed_given,
                       "Seed of the whole run (the GA and every trial), stored in the run's "
                       "config as --set seed=S would; the same build, config and seed give the "
                       "same run")
      ->default_str("the config's seed");
  AddSessionOptions(evolve_cmd, &o->session);

  return evolve_cmd;
}

// The resume command, parsed into *o.
CLI::App* AddResumeCommand(CLI::App& app, ResumeOptions* o) {
  CLI::App* resume_cmd = cli::AddCommand(
      app, "resume",
      "Continue the run in DIR from its last checkpoint, reusing every stored evaluation; the "
      "result is the one an undisturbed run gives");
  resume_cmd->add_option("DIR", o->run_dir, "Run directory")->required();
  resume_cmd->add_flag("--allow-other-build", o->allow_other_build,
                       "Continue a run that another build started (its results may then differ "
                       "from an undisturbed run)");
  AddSessionOptions(resume_cmd, &o->session);

  return resume_cmd;
}

// The export command, parsed into *o; *argos_element is its --argos-element.
CLI::App* AddExportCommand(CLI::App& app, ExportOptions* o, CLI::Option** argos_element) {
  CLI::App* export_cmd = cli::AddCommand(
      app, "export",
      "Print or write the best genome (json, argos, argos-experiment), the history (csv), "
      "every evaluation (evaluations) or every trial of every evaluation (trials)");
  export_cmd->add_option("DIR", o->run_dir, "Run directory")->required();
  export_cmd
      ->add_option("--format", o->format,
                   "json: the best genome with fitness and provenance; argos: CPFA-ARGoS's "
                   "<loop_functions> for the evolved setting, the genome as <CPFA> (USV in "
                   "degrees) and <settings> with the targets and, for MPFA, NestPosition_i; "
                   "argos-experiment: a whole CPFA-ARGoS experiment file for the setting; "
                   "csv: one row per generation; evaluations: CSV, one row per evaluated "
                   "genome (generation, individual, the seven genes, fitness, trial sd, "
                   "worker, seconds); trials: CSV, one row per trial of every evaluation "
                   "(seed, deliveries, pickups, times). docs/outputs.md describes every field")
      ->required()
      ->check(CLI::IsMember({"json", "csv", "argos", "argos-experiment", "evaluations", "trials"}));
  *argos_element = export_cmd->add_option(
      "--argos-element", o->argos_element,
      "With --format argos: CPFA for CPFA-ARGoS's loop functions (its <CPFA> "
      "element, also for MPFA runs, with the nests in <settings>), MPFA for the "
      "bare <MPFA .../> element of iAnt-ARGoS's MPFA code");
  (*argos_element)->check(CLI::IsMember({"CPFA", "MPFA"}));
  export_cmd->add_option("--out", o->out, "Write to this file instead of stdout")
      ->default_str("stdout");

  return export_cmd;
}

}  // namespace

int ForageMasterMain(int argc, char** argv) {
  std::unique_ptr<CLI::App> app = cli::NewApp(
      "forage-master",
      "forage-master: evolves CPFA / MPFA genomes with the paper's genetic algorithm or CMA-ES, "
      "whose evaluations "
      "run in forage-worker processes, storing every evaluation in RUN_DIR/run.db.",
      "forage-master " + proto::BuildId(), MasterManSections());
  app->require_subcommand(1);

  EvolveOptions evolve;
  CLI::App* evolve_cmd = AddEvolveCommand(*app, &evolve);
  ResumeOptions resume;
  CLI::App* resume_cmd = AddResumeCommand(*app, &resume);

  StatusOptions status;
  CLI::App* status_cmd = cli::AddCommand(
      *app, "status", "Print the generations done, best and mean fitness, and the best genome");
  status_cmd->add_option("DIR", status.run_dir, "Run directory")->required();
  status_cmd->add_flag("--json", status.json,
                       "Print the status as JSON (schema forage.status/1, docs/outputs.md)");
  status_cmd->add_flag("--follow", status.follow,
                       "Keep reading the run and print each generation as it is stored, until "
                       "the run finishes (with --json: the whole status as one JSON line each "
                       "time)");
  status_cmd->add_option("--poll", status.poll_seconds, "With --follow: seconds between reads")
      ->check(CLI::Range(0.05, 3600.0));

  std::string keygen_dir;
  CLI::App* keygen_cmd = cli::AddCommand(
      *app, "keygen",
      "Write CURVE keys into DIR: master.key[_secret], worker.key[_secret] (secrets mode 0600) "
      "and authorized_workers; then evolve --keys DIR and forage-worker --keys DIR");
  keygen_cmd
      ->add_option("DIR", keygen_dir,
                   "Key directory (made if missing; keys are never "
                   "overwritten)")
      ->required();

  std::string verify_dir;
  CLI::App* verify_cmd = cli::AddCommand(
      *app, "verify",
      "Check every row of DIR/run.db against its digest, and every stored fitness, seed, "
      "statistic and checkpoint against what it comes from; exit 1 listing each problem");
  verify_cmd->add_option("DIR", verify_dir, "Run directory")->required();

  ExportOptions export_options;
  CLI::Option* argos_element = nullptr;
  AddExportCommand(*app, &export_options, &argos_element);

  ReportOptions report;
  CLI::App* report_cmd = cli::AddCommand(
      *app, "report",
      "Write the run report: one self-contained HTML page with fitness and diversity per "
      "generation, each gene's spread, the validation candidates and the exported genome, "
      "workers and throughput, the config and the replay (evolve keeps DIR/report.html "
      "current)");
  report_cmd->add_option("DIR", report.run_dir, "Run directory (a read-only copy will do)")
      ->required();
  report_cmd->add_option("--out", report.out, "Write the page to this file instead of stdout")
      ->default_str("stdout");

  if (const int code = cli::Parse(*app, argc, argv); code >= 0) return code;
  SetUpTerminal({(evolve_cmd->parsed() && evolve.session.quiet) ||
                 (resume_cmd->parsed() && resume.session.quiet)});
  try {
    if (evolve_cmd->parsed()) return Evolve(evolve);
    if (resume_cmd->parsed()) return Resume(resume);
    if (status_cmd->parsed()) return StatusCommand(status);
    if (verify_cmd->parsed()) return Verify(verify_dir);
    if (keygen_cmd->parsed()) return Keygen(keygen_dir);
    if (report_cmd->parsed()) return ReportCommand(report);
    export_options.argos_element_given = argos_element->count() > 0;
    return ExportCommand(export_options);
  } catch (const std::exception& e) {
    std::cerr << "forage-master: " << e.what() << "\n";
    return kExitRuntime;
  }
}

}  // namespace forage::master
