#include "forage/master/master_commands.h"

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
#include "forage/master/console_progress.h"
#include "forage/master/dispatcher.h"
#include "forage/master/evolution.h"
#include "forage/master/exporters.h"
#include "forage/master/local_workers.h"
#include "forage/master/progress_log.h"
#include "forage/master/run_lock.h"
#include "forage/master/run_report.h"
#include "forage/master/run_store.h"
#include "forage/master/run_verify.h"
#include "forage/master/terminal.h"
#include "forage/master/worker_keys.h"
#include "forage/proto/config_loader.h"
#include "forage/proto/convert.h"
#include "forage/proto/protocol.h"
#include "man_page.h"
#include "open_run.h"
#include "report_command.h"
#include "status_command.h"

namespace forage::master {

namespace {

std::atomic<bool> g_interrupted{false};
void OnSignal(int) { g_interrupted = true; }

// True for tcp endpoints on the loopback interface (and ipc / inproc).
bool IsLoopback(const std::string& endpoint) {
  if (endpoint.rfind("tcp://", 0) != 0) return true;
  const std::string rest = endpoint.substr(6);
  return rest.rfind("127.", 0) == 0 || rest.rfind("localhost:", 0) == 0 ||
         rest.rfind("[::1]:", 0) == 0;
}

// What evolve and resume were asked for on the command line.
struct SessionOptions {
  int64_t max_message_bytes = proto::kMaxMessageBytes;
  int local_workers = -1;  // < 0: one per core, or 0 with --bind
  int worker_threads = 1;
  std::string bind = "tcp://127.0.0.1:*";
  bool bind_given = false;
  int max_attempts = 3;
  double min_task_deadline_seconds = 30.0;
  std::string keys_dir;   // --keys: a key directory of `keygen`
  bool insecure = false;  // --insecure: no CURVE at all
  bool quiet = false;
};

// Whether a result of the config fits in the largest frame the master takes;
// prints why not.
bool ResultsFit(const pb::ExperimentConfig& config, const SessionOptions& s) {
  const double bytes = proto::EstimatedResultBytes(config, config.ga().trials());
  if (bytes <= static_cast<double>(s.max_message_bytes)) return true;
  std::cerr << "forage-master: a result of " << config.ga().trials() << " trials of "
            << config.robots() << " robots would be about " << static_cast<int64_t>(bytes)
            << " bytes, more than --max-message-bytes " << s.max_message_bytes
            << ": every worker's answer would be dropped; raise it or lower ga.trials\n";
  return false;
}

// Refuses a session that would let any host that reaches its endpoint join
// as a worker, unless the user asked for exactly that.
bool SecureEnough(const SessionOptions& s) {
  if (!s.keys_dir.empty() || s.insecure || IsLoopback(s.bind)) return true;
  std::cerr << "forage-master: binding " << s.bind
            << " without --keys would let any host that reaches it join as a worker and send "
               "results: make keys with `forage-master keygen DIR` and give --keys DIR here and "
               "to every worker, or say --insecure on a network you trust\n";
  return false;
}

// After parsing: the defaults that depend on other flags.
void ResolveSession(SessionOptions* s) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  // One machine by default: as many one-thread workers as cores; with --bind
  // and no --local-workers, the workers are expected from elsewhere.
  if (s->local_workers < 0) s->local_workers = s->bind_given ? 0 : static_cast<int>(cores);
}

// Writes the finished run's exports into its directory; false (each failure
// logged) when any could not be written.
bool WriteExports(RunStore& store, const std::string& dir) {
  bool all = true;
  for (ExportFormat f : {ExportFormat::kJson, ExportFormat::kArgos, ExportFormat::kArgosExperiment,
                         ExportFormat::kCsv}) {
    std::string text, error;
    const std::string path = (std::filesystem::path(dir) / DefaultExportName(f)).string();
    if (!Export(store, f, ExportStyle{}, &text, &error) || !WriteOutputFile(path, text, &error)) {
      spdlog::error("could not write {}: {}", path, error);
      all = false;
    }
  }
  return all;
}

// Runs (or continues) the evolution stored in `store` with workers.
// *started says whether it got as far as evaluating (the endpoint bound and
// the local workers started).
int RunSession(RunStore& store, const std::string& dir, const proto::LoadedConfig& config,
               const SessionOptions& session, bool* started) {
  *started = false;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGUSR1, OnSignal);  // Slurm's warning before the time limit
  const GaParams params = RunParams(store, config.proto);
  {
    std::string log_error;
    const std::string log = (std::filesystem::path(dir) / "master.log").string();
    if (!AddLogFile(log, &log_error)) spdlog::warn("no log file: {}", log_error);
  }

  std::unique_ptr<LocalWorkers> pool;
  bool supervising = true;  // restart dead local workers while the run goes on
  DispatcherOptions options;
  options.bind = session.bind;
  options.run_id = store.info().run_id;
  options.build_id = proto::BuildId();
  options.config = config.proto;
  // Spelled out, so that workers score trials by the run's count even where
  // the config leaves it to a profile whose default a later build changed.
  options.config.mutable_model()->set_fitness_count(proto::FromFitnessCount(params.fitness_count));
  options.book.max_attempts = session.max_attempts;
  options.book.deadline_floor =
      std::chrono::milliseconds(static_cast<int64_t>(session.min_task_deadline_seconds * 1000.0));
  options.max_message_bytes = session.max_message_bytes;
  options.interrupted = [] { return g_interrupted.load(); };
  // With only loopback bound, no worker but the local ones can ever come.
  const bool loopback_only = IsLoopback(session.bind);
  const std::string workers_log = (std::filesystem::path(dir) / "workers.log").string();
  const int local_count = session.local_workers;
  options.hopeless = [&pool, loopback_only, workers_log, local_count](int live_workers,
                                                                      const std::string& stalled) {
    if (!pool || !loopback_only) return std::string();
    // Stalled with every local worker up (none is about to restart as a new peer).
    if (live_workers >= local_count && !stalled.empty()) {
      return stalled + ", and only the " + std::to_string(live_workers) +
             " local worker(s) can connect; resume with more --local-workers";
    }
    if (live_workers > 0 || !pool->Exhausted()) return std::string();
    return "every local worker has died and none will be restarted (limit " +
           std::to_string(pool->max_restarts()) + " restarts); see their messages in " +
           workers_log + ", fix the cause, then resume";
  };
  options.on_turn = [&pool, &supervising] {
    if (pool && supervising) pool->Supervise();
  };
  options.stored = [&store](int generation, int individual) -> std::optional<StoredEvaluation> {
    std::optional<EvaluationRecord> r;
    std::string error;
    if (!store.LoadEvaluation(generation, individual, &r, &error) || !r) return std::nullopt;
    StoredEvaluation e;
    if (!e.genome.ParseFromString(r->genome) || !e.trials.ParseFromString(r->trials)) {
      return std::nullopt;
    }
    e.worker = r->worker;
    return e;
  };
  std::string error;
  std::string local_keys;  // what local workers get as --keys
  if (!session.keys_dir.empty()) {
    CurveServer curve;
    if (!LoadServerKeys(session.keys_dir, &curve, &error)) {
      std::cerr << "forage-master: " << error << "\n";
      return kExitBadInput;
    }
    if (session.local_workers > 0 &&
        !std::filesystem::exists(std::filesystem::path(session.keys_dir) / "worker.key_secret")) {
      std::cerr << "forage-master: local workers need " << session.keys_dir
                << "/worker.key_secret (or --local-workers 0)\n";
      return kExitBadInput;
    }
    options.curve = std::move(curve);
    local_keys = session.keys_dir;
  } else if (!session.insecure) {
    // Loopback without keys: keys made for this session, so that other users
    // of this machine cannot join either.
    CurveServer curve;
    if (!MakeRunKeys(dir, &curve, &local_keys, &error)) {
      std::cerr << "forage-master: " << error << "\n";
      return kExitRuntime;
    }
    options.curve = std::move(curve);
  }
  ZmqDispatcher dispatcher(options);
  if (!dispatcher.Start(&error)) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitBadInput;
  }
  if (!options.curve) {
    spdlog::warn(
        "binding {} with --insecure: the endpoint is unauthenticated and unencrypted; any "
        "process that reaches it can join as a worker",
        dispatcher.endpoint());
  }
  const std::string endpoint_file = (std::filesystem::path(dir) / "endpoint").string();
  if (!WriteOutputFile(endpoint_file, dispatcher.endpoint() + "\n", &error)) {
    spdlog::warn("{}", error);
  }
  // The file says where this master listens: gone when it no longer does
  // (a master killed outright leaves it, and the next one rewrites it).
  const struct RemoveOnReturn {
    const std::string& path;
    ~RemoveOnReturn() {
      std::error_code ec;
      std::filesystem::remove(path, ec);
    }
  } endpoint_guard{endpoint_file};
  spdlog::info("run {} in {}: workers connect to {}{}", store.info().run_id, dir,
               dispatcher.endpoint(), local_keys.empty() ? "" : " with --keys " + local_keys);
  if (session.local_workers > 0) {
    pool = std::make_unique<LocalWorkers>(FindWorkerBinary(), dispatcher.endpoint(),
                                          session.local_workers, session.worker_threads,
                                          workers_log, local_keys);
    if (!pool->Start(&error)) {
      std::cerr << "forage-master: " << error << "\n";
      return kExitRuntime;
    }
  }
  *started = true;
  const auto workers = [&dispatcher] { return dispatcher.live_workers(); };
  ConsoleProgress console(MakeOptimiser(params, store.info().seed)->GenerationLimit(), workers);
  ProgressLog progress_log((std::filesystem::path(dir) / "progress.jsonl").string(), workers);
  RunReportWriter report(store, dir);
  ProgressTee progress({&console, &progress_log, &report});
  Evolution evolution(params, store.info().seed, store, dispatcher, &progress);
  // A run with an open dispute about a stored evaluation has not finished:
  // it may yet turn out wrong.
  const bool ok = evolution.Run(&error) && dispatcher.Settle(&error);
  supervising = false;
  dispatcher.SayGoodbye(ok ? "run finished" : "master stopping");
  dispatcher.Idle(200);  // let the goodbyes leave before the socket closes
  if (pool) pool->StopAll();
  const DispatcherStats& st = dispatcher.stats();
  spdlog::info(
      "tasks sent {}, results accepted {}, duplicates {}, determinism errors {}, disputes "
      "resolved {}, frames dropped {}, results rejected {}, results unassigned {}, deadlines "
      "missed {}, workers lost {}, workers quarantined {}, workers refused {}",
      st.tasks_sent, st.results_accepted, st.duplicates, st.determinism_errors,
      st.disputes_resolved, st.frames_dropped, st.results_rejected, st.results_unassigned,
      st.deadlines_missed, st.workers_lost, st.workers_quarantined, st.workers_refused);
  if (!ok) {
    std::cerr << "forage-master: generation " << evolution.generation() << ": " << error
              << "\nEverything evaluated so far is stored; continue with: forage-master resume "
              << dir << "\n";
    return kExitRuntime;
  }
  if (!WriteExports(store, dir)) {
    std::cerr << "forage-master: the run is finished and stored in " << store.path()
              << ", but its exports could not all be written (see above); write them with "
                 "`forage-master export "
              << dir << " --format json --out FILE` (and csv, argos, argos-experiment)\n";
    return kExitRuntime;
  }
  if (std::string why; !WriteRunReplay(store, dir, &why)) {
    spdlog::warn("the replay of the best genome was not written: {}", why);
  }
  report.Write();  // with the validation, the exported genome and its replay
  std::cout << "finished: best genome in " << (std::filesystem::path(dir) / "best.json").string()
            << " (ARGoS loop functions in best.argos.xml, an ARGoS experiment file in "
               "best.experiment.argos, history in history.csv, the run report in "
               "report.html)\n";
  return kExitOk;
}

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
    code = RunSession(*store, dir, config, session, &started);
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
  return RunSession(*store, dir, config, o.session, &started);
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

// The flags evolve and resume share.
void AddSessionOptions(CLI::App* cmd, SessionOptions* s) {
  cmd->add_option("--local-workers", s->local_workers,
                  "forage-worker processes to start and supervise on this machine (each dead "
                  "one is restarted)")
      ->check(CLI::Range(0, 1024))
      ->default_str("one per core; 0 with --bind");
  cmd->add_option("--worker-threads", s->worker_threads, "Simulation threads of each local worker")
      ->check(CLI::Range(1, 1024));
  cmd->add_option_function<std::string>(
         "--bind",
         [s](const std::string& endpoint) {
           s->bind = endpoint;
           s->bind_given = true;
         },
         "ZeroMQ endpoint to bind, where workers connect (e.g. tcp://0.0.0.0:5555 for workers "
         "on other machines); the bound endpoint is written to RUN_DIR/endpoint")
      ->check(cli::Endpoint(/*wildcard_port=*/true))
      ->default_str("tcp://127.0.0.1:* (loopback, a free port)");
  cmd->add_option("--max-attempts", s->max_attempts,
                  "Distinct proven workers one evaluation may fail on (the worker lost, an "
                  "error reply, an invalid result) before the run stops naming the genome")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--min-task-deadline", s->min_task_deadline_seconds,
                  "Least time a worker is given for one evaluation, seconds; the deadline is "
                  "this plus 5 x the run's median time per trial x the task's trials, per task "
                  "queued ahead, and a task past it is sent to another worker")
      ->check(CLI::Range(0.1, 86400.0));
  CLI::Option* keys =
      cmd->add_option("--keys", s->keys_dir,
                      "Key directory of `forage-master keygen`: admit only workers whose CURVE key "
                      "is in DIR/authorized_workers, and encrypt their traffic")
          ->check(CLI::ExistingDirectory)
          ->default_str("keys made for the run in RUN_DIR/keys (loopback only)");
  cmd->add_flag("--insecure", s->insecure,
                "No authentication or encryption: any process that reaches the endpoint may "
                "join (needed to bind a non-loopback endpoint without --keys)")
      ->excludes(keys);
  cmd->add_flag("--quiet", s->quiet,
                "Print warnings, errors and the result only: no live bar, no per-generation "
                "lines (RUN_DIR/master.log still gets everything)");
  cmd->add_option("--max-message-bytes", s->max_message_bytes,
                  "Largest frame accepted from a worker, bytes; a larger one drops the peer")
      ->check(CLI::Range(int64_t{1024}, int64_t{1} << 40));
}

}  // namespace

int ForageMasterMain(int argc, char** argv) {
  std::unique_ptr<CLI::App> app = cli::NewApp(
      "forage-master",
      "forage-master: evolves CPFA / MPFA genomes with a genetic algorithm whose evaluations "
      "run in forage-worker processes, storing every evaluation in RUN_DIR/run.db.",
      "forage-master " + proto::BuildId(), MasterManSections());
  app->require_subcommand(1);

  EvolveOptions evolve;
  CLI::App* evolve_cmd = cli::AddCommand(
      *app, "evolve",
      "Start an evolution of CONFIG in a new run directory, with local workers by default; "
      "writes best.json, best.argos.xml, best.experiment.argos and history.csv there when it "
      "finishes");
  evolve_cmd->add_option("CONFIG", evolve.config, "Experiment config (text proto)")->required();
  evolve_cmd
      ->add_option("--run-dir", evolve.run_dir, "New run directory (refused if it holds a run)")
      ->required()
      ->check(CLI::Validator(
          [](std::string& dir) { return dir.empty() ? std::string("is empty") : std::string(); },
          "DIR"));
  cli::SetCompletionWords(
      evolve_cmd
          ->add_option("--set", evolve.sets,
                       "Override a config field, FIELD=VALUE (repeatable), e.g. --set "
                       "ga.population=20; the run stores the config with the overrides")
          ->default_str("none"),
      proto::OverrideCompletions());
  cli::AddOptionalUint(evolve_cmd, "--seed", &evolve.seed, &evolve.seed_given,
                       "Seed of the whole run (the GA and every trial), stored in the run's "
                       "config as --set seed=S would; the same build, config and seed give the "
                       "same run")
      ->default_str("the config's seed");
  AddSessionOptions(evolve_cmd, &evolve.session);

  ResumeOptions resume;
  CLI::App* resume_cmd = cli::AddCommand(
      *app, "resume",
      "Continue the run in DIR from its last checkpoint, reusing every stored evaluation; the "
      "result is the one an undisturbed run gives");
  resume_cmd->add_option("DIR", resume.run_dir, "Run directory")->required();
  resume_cmd->add_flag("--allow-other-build", resume.allow_other_build,
                       "Continue a run that another build started (its results may then differ "
                       "from an undisturbed run)");
  AddSessionOptions(resume_cmd, &resume.session);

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
  CLI::App* export_cmd = cli::AddCommand(
      *app, "export",
      "Print or write the best genome (json, argos, argos-experiment), the history (csv), "
      "every evaluation (evaluations) or every trial of every evaluation (trials)");
  export_cmd->add_option("DIR", export_options.run_dir, "Run directory")->required();
  export_cmd
      ->add_option("--format", export_options.format,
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
  CLI::Option* argos_element = export_cmd->add_option(
      "--argos-element", export_options.argos_element,
      "With --format argos: CPFA for CPFA-ARGoS's loop functions (its <CPFA> "
      "element, also for MPFA runs, with the nests in <settings>), MPFA for the "
      "bare <MPFA .../> element of iAnt-ARGoS's MPFA code");
  argos_element->check(CLI::IsMember({"CPFA", "MPFA"}));
  export_cmd->add_option("--out", export_options.out, "Write to this file instead of stdout")
      ->default_str("stdout");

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
