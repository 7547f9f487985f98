#include "forage/master/master_commands.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "forage/master/console_progress.h"
#include "forage/master/dispatcher.h"
#include "forage/master/evolution.h"
#include "forage/master/exporters.h"
#include "forage/master/local_workers.h"
#include "forage/master/run_store.h"
#include "forage/proto/config_loader.h"
#include "forage/proto/flags.h"
#include "forage/proto/protocol.h"
#include "forage/sim_core/rng.h"

namespace forage::master {

namespace {

using proto::kExitBadInput;
using proto::kExitOk;
using proto::kExitRuntime;

const char kUsage[] =
    "usage:\n"
    "  forage-master --version\n"
    "  forage-master evolve CONFIG --run-dir DIR [--local-workers N] [--worker-threads N]\n"
    "                       [--bind ENDPOINT] [--seed S] [--max-attempts N]\n"
    "                       [--max-message-bytes N]\n"
    "  forage-master resume DIR [--local-workers N] [--worker-threads N] [--bind ENDPOINT]\n"
    "                       [--max-attempts N] [--allow-other-build]\n"
    "  forage-master status DIR\n"
    "  forage-master export DIR --format json|csv|argos [--out FILE]\n";

std::atomic<bool> g_interrupted{false};
void OnSignal(int) { g_interrupted = true; }

int BadInput(const std::string& message) {
  std::cerr << "forage-master: " << message << "\n" << kUsage;
  return kExitBadInput;
}

bool ReadText(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return true;
}

bool WriteText(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  return !ec;
}

uint64_t Fnv1a(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string RunId(const std::string& config_text, uint64_t seed, const std::string& build) {
  char buf[24];
  std::snprintf(
      buf, sizeof buf, "%016llx",
      static_cast<unsigned long long>(sim::MixSeed(Fnv1a(config_text), seed, Fnv1a(build))));
  return buf;
}

std::string NowUtc() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// True for tcp endpoints on the loopback interface (and ipc / inproc).
bool IsLoopback(const std::string& endpoint) {
  if (endpoint.rfind("tcp://", 0) != 0) return true;
  const std::string rest = endpoint.substr(6);
  return rest.rfind("127.", 0) == 0 || rest.rfind("localhost:", 0) == 0 ||
         rest.rfind("[::1]:", 0) == 0;
}

struct SessionOptions {
  int64_t max_message_bytes = proto::kMaxMessageBytes;
  int local_workers = 0;
  int worker_threads = 1;
  std::string bind;
  int max_attempts = 3;
};

bool ParseSessionFlags(const proto::Flags& flags, SessionOptions* s, std::string* error) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  int64_t workers = 0, threads = 0, attempts = 0, max_bytes = 0;
  // One machine by default: as many one-thread workers as cores; with --bind
  // and no --local-workers, the workers are expected from elsewhere.
  const int64_t default_workers = flags.Has("bind") ? 0 : static_cast<int64_t>(cores);
  if (!flags.GetInt("local-workers", default_workers, &workers, error) ||
      !flags.GetInt("worker-threads", 1, &threads, error) ||
      !flags.GetInt("max-attempts", 3, &attempts, error) ||
      !flags.GetInt("max-message-bytes", proto::kMaxMessageBytes, &max_bytes, error)) {
    return false;
  }
  if (max_bytes < 1024) {
    *error = "--max-message-bytes must be at least 1024";
    return false;
  }
  s->max_message_bytes = max_bytes;
  if (workers < 0 || workers > 1024) {
    *error = "--local-workers must be within [0, 1024]";
    return false;
  }
  if (threads < 1 || threads > 1024) {
    *error = "--worker-threads must be within [1, 1024]";
    return false;
  }
  if (attempts < 1 || attempts > 100) {
    *error = "--max-attempts must be within [1, 100]";
    return false;
  }
  s->local_workers = static_cast<int>(workers);
  s->worker_threads = static_cast<int>(threads);
  s->max_attempts = static_cast<int>(attempts);
  s->bind = flags.Get("bind", "tcp://127.0.0.1:*");
  return true;
}

void WriteExports(RunStore& store, const std::string& dir) {
  for (ExportFormat f : {ExportFormat::kJson, ExportFormat::kArgos, ExportFormat::kCsv}) {
    std::string text, error;
    const std::string path = (std::filesystem::path(dir) / DefaultExportName(f)).string();
    if (!Export(store, f, &text, &error) || !WriteText(path, text)) {
      spdlog::warn("could not write {}: {}", path, error);
    }
  }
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
  const GaParams params = ParamsFromConfig(config.proto);

  std::unique_ptr<LocalWorkers> pool;
  bool supervising = true;  // restart dead local workers while the run goes on
  DispatcherOptions options;
  options.bind = session.bind;
  options.run_id = store.info().run_id;
  options.build_id = proto::BuildId();
  options.config = config.proto;
  options.max_attempts = session.max_attempts;
  options.max_message_bytes = session.max_message_bytes;
  options.interrupted = [] { return g_interrupted.load(); };
  // With only loopback bound, no worker but the local ones can ever come.
  const bool loopback_only = IsLoopback(session.bind);
  options.hopeless = [&pool, loopback_only](int live_workers) {
    if (!pool || !loopback_only || live_workers > 0 || !pool->Exhausted()) return std::string();
    return "every local worker has died and none will be restarted (limit " +
           std::to_string(pool->max_restarts()) +
           " restarts); see the workers' messages above, fix the cause, then resume";
  };
  options.on_turn = [&pool, &supervising] {
    if (pool && supervising) pool->Supervise();
  };
  options.stored_trials = [&store](int generation, int individual) {
    std::optional<EvaluationRecord> r;
    std::string error;
    if (!store.LoadEvaluation(generation, individual, &r, &error) || !r) return std::string();
    return r->trials;
  };
  ZmqDispatcher dispatcher(options);
  std::string error;
  if (!dispatcher.Start(&error)) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitBadInput;
  }
  if (!IsLoopback(dispatcher.endpoint())) {
    spdlog::warn(
        "binding {}: this endpoint is unauthenticated and unencrypted; any host that "
        "reaches it can join as a worker. Use it only on a trusted network.",
        dispatcher.endpoint());
  }
  WriteText((std::filesystem::path(dir) / "endpoint").string(), dispatcher.endpoint() + "\n");
  spdlog::info("run {} in {}: workers connect to {}", store.info().run_id, dir,
               dispatcher.endpoint());
  if (session.local_workers > 0) {
    pool = std::make_unique<LocalWorkers>(FindWorkerBinary(), dispatcher.endpoint(),
                                          session.local_workers, session.worker_threads);
    if (!pool->Start(&error)) {
      std::cerr << "forage-master: " << error << "\n";
      return kExitRuntime;
    }
  }
  *started = true;
  ConsoleProgress progress(params.generations, [&dispatcher] { return dispatcher.live_workers(); });
  Evolution evolution(params, store.info().seed, store, dispatcher, &progress);
  const bool ok = evolution.Run(&error);
  supervising = false;
  dispatcher.SayGoodbye(ok ? "run finished" : "master stopping");
  dispatcher.Idle(200);  // let the goodbyes leave before the socket closes
  if (pool) pool->StopAll();
  const DispatcherStats& st = dispatcher.stats();
  spdlog::info(
      "tasks sent {}, results accepted {}, duplicates {}, determinism errors {}, frames "
      "dropped {}, results rejected {}, workers lost {}",
      st.tasks_sent, st.results_accepted, st.duplicates, st.determinism_errors, st.frames_dropped,
      st.results_rejected, st.workers_lost);
  if (!ok) {
    std::cerr << "forage-master: generation " << evolution.generation() << ": " << error
              << "\nEverything evaluated so far is stored; continue with: forage-master resume "
              << dir << "\n";
    return kExitRuntime;
  }
  WriteExports(store, dir);
  std::string best;
  Export(store, ExportFormat::kJson, &best, &error);
  std::cout << "finished: best genome in " << (std::filesystem::path(dir) / "best.json").string()
            << " (ARGoS element in best.argos.xml, history in history.csv)\n";
  return kExitOk;
}

int Evolve(const proto::Flags& flags) {
  if (flags.positional().size() != 2) return BadInput("evolve takes exactly one CONFIG");
  if (!flags.Has("run-dir")) return BadInput("evolve needs --run-dir DIR");
  const std::string config_path = flags.positional()[1];
  const std::string dir = flags.Get("run-dir");
  proto::LoadedConfig config;
  std::vector<proto::ConfigError> errors;
  if (!proto::LoadExperimentFile(config_path, &config, &errors)) {
    std::cerr << proto::FormatErrors(errors);
    return kExitBadInput;
  }
  std::string text, error;
  ReadText(config_path, &text);
  uint64_t seed = 0;
  SessionOptions session;
  if (!flags.GetUint("seed", config.proto.seed(), &seed, &error) ||
      !ParseSessionFlags(flags, &session, &error)) {
    return BadInput(error);
  }
  RunInfo info;
  info.config_name = config_path;
  info.config_text = text;
  info.seed = seed;
  info.build_id = proto::BuildId();
  info.run_id = RunId(text, seed, info.build_id);
  info.created_utc = NowUtc();
  std::unique_ptr<RunStore> store = RunStore::Create(dir, info, &error);
  if (!store) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitBadInput;
  }
  bool started = false;
  const int code = RunSession(*store, dir, config, session, &started);
  if (!started) {
    // Nothing was evaluated: leave no run behind, so that the same command,
    // corrected, can be given again.
    std::error_code ec;
    std::filesystem::remove(std::filesystem::path(dir) / "endpoint", ec);
    if (!RunStore::DiscardUnstarted(std::move(store), &error)) {
      std::cerr << "forage-master: " << error << "\n";
    }
  }
  return code;
}

// Opens DIR's store and its config; prints the problem and returns false.
bool OpenRun(const std::string& dir, std::unique_ptr<RunStore>* store,
             proto::LoadedConfig* config) {
  std::string error;
  *store = RunStore::Open(dir, &error);
  if (!*store) {
    std::cerr << "forage-master: " << error << "\n";
    return false;
  }
  std::vector<proto::ConfigError> errors;
  if (!proto::LoadExperimentText((*store)->info().config_text, (*store)->info().config_name, config,
                                 &errors)) {
    std::cerr << "forage-master: the config stored in " << (*store)->path()
              << " no longer validates:\n"
              << proto::FormatErrors(errors);
    return false;
  }
  return true;
}

int Resume(const proto::Flags& flags) {
  if (flags.positional().size() != 2) return BadInput("resume takes exactly one DIR");
  const std::string dir = flags.positional()[1];
  std::unique_ptr<RunStore> store;
  proto::LoadedConfig config;
  if (!OpenRun(dir, &store, &config)) return kExitBadInput;
  if (store->info().build_id != proto::BuildId() && !flags.Has("allow-other-build")) {
    std::cerr << "forage-master: " << dir << " was started by build " << store->info().build_id
              << ", this is build " << proto::BuildId()
              << "; results would not match an undisturbed run (use --allow-other-build to "
                 "continue anyway)\n";
    return kExitBadInput;
  }
  SessionOptions session;
  std::string error;
  if (!ParseSessionFlags(flags, &session, &error)) return BadInput(error);
  bool started = false;
  return RunSession(*store, dir, config, session, &started);
}

int Status(const proto::Flags& flags) {
  if (flags.positional().size() != 2) return BadInput("status takes exactly one DIR");
  const std::string dir = flags.positional()[1];
  std::unique_ptr<RunStore> store;
  proto::LoadedConfig config;
  if (!OpenRun(dir, &store, &config)) return kExitBadInput;
  const RunInfo& info = store->info();
  std::vector<GenerationRecord> history;
  std::string error;
  if (!store->History(&history, &error)) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitRuntime;
  }
  const GaParams params = ParamsFromConfig(config.proto);
  std::printf("run %s: %s, seed %llu, build %s, created %s\n", info.run_id.c_str(),
              info.config_name.c_str(), static_cast<unsigned long long>(info.seed),
              info.build_id.c_str(), info.created_utc.c_str());
  std::printf("population %d, at most %d generations after the initial one, %d trials\n",
              params.population, params.generations, params.trials);
  std::printf("%10s %10s %10s %10s %12s\n", "generation", "best", "mean", "diversity",
              "best so far");
  for (const GenerationRecord& r : history) {
    std::printf("%10d %10.3f %10.3f %10.4f %12.3f\n", r.generation, r.best, r.mean, r.diversity,
                r.best_so_far);
  }
  const bool finished = !history.empty() && !history.back().stop_reason.empty();
  if (finished) {
    std::printf("finished after generation %d: %s\n", history.back().generation,
                history.back().stop_reason.c_str());
  } else {
    const int next = history.empty() ? 0 : history.back().generation + 1;
    std::vector<EvaluationRecord> partial;
    store->LoadEvaluations(next, &partial, &error);
    std::printf("in progress: generation %d, %zu of %d evaluations stored\n", next, partial.size(),
                params.population);
  }
  if (!history.empty()) {
    pb::Genome g;
    g.ParseFromString(history.back().best_so_far_genome);
    double genes[sim::kGenomeSize];
    sim::GenomeToArray(proto::ToGenome(g), genes);
    std::printf("best genome (fitness %.3f, generation %d):", history.back().best_so_far,
                history.back().best_so_far_generation);
    for (int i = 0; i < sim::kGenomeSize; ++i) {
      const sim::GeneInfo& gene = sim::kGenes[i];
      std::printf(" %s %.6g", gene.name, genes[i]);
      // A gene whose ARGoS unit differs (USV) is shown in both: "usv 0.1222 rad (7.002 deg)".
      if (gene.argos_unit[0] != '\0') {
        std::printf(" %s (%.3f %s)", gene.unit, genes[i] * gene.argos_scale, gene.argos_unit);
      }
    }
    std::printf("\n");
  }
  return kExitOk;
}

int ExportCommand(const proto::Flags& flags) {
  if (flags.positional().size() != 2) return BadInput("export takes exactly one DIR");
  ExportFormat format;
  if (!ParseExportFormat(flags.Get("format"), &format)) {
    return BadInput("--format must be json, csv or argos");
  }
  std::string error;
  std::unique_ptr<RunStore> store = RunStore::Open(flags.positional()[1], &error);
  if (!store) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitBadInput;
  }
  std::string text;
  if (!Export(*store, format, &text, &error)) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitRuntime;
  }
  if (flags.Has("out")) {
    if (!WriteText(flags.Get("out"), text)) {
      std::cerr << "forage-master: cannot write " << flags.Get("out") << "\n";
      return kExitRuntime;
    }
  } else {
    std::cout << text;
  }
  return kExitOk;
}

}  // namespace

int ForageMasterMain(int argc, char** argv) {
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  spdlog::flush_on(spdlog::level::info);
  if (argc < 2) return BadInput("missing command");
  const std::string command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    std::cout << kUsage;
    return kExitOk;
  }
  if (command == "--version" || command == "version") {
    std::cout << "forage-master " << proto::BuildId() << "\n";
    return kExitOk;
  }
  proto::Flags flags;
  if (command == "evolve" || command == "resume") {
    flags.Value("local-workers");
    flags.Value("worker-threads");
    flags.Value("bind");
    flags.Value("max-attempts");
    flags.Value("max-message-bytes");
    if (command == "evolve") {
      flags.Value("run-dir");
      flags.Value("seed");
    } else {
      flags.Switch("allow-other-build");
    }
  } else if (command == "export") {
    flags.Value("format");
    flags.Value("out");
  } else if (command != "status") {
    return BadInput("unknown command '" + command + "'");
  }
  std::string error;
  if (!flags.Parse(argc, argv, 1, &error)) return BadInput(error);
  if (command == "evolve") return Evolve(flags);
  if (command == "resume") return Resume(flags);
  if (command == "status") return Status(flags);
  return ExportCommand(flags);
}

}  // namespace forage::master
