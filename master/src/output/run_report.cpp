#include "forage/master/output/run_report.h"

#include <fcntl.h>
#include <google/protobuf/util/json_util.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "forage/common/json_writer.h"
#include "forage/common/output_file.h"
#include "forage/common/read_file.h"
#include "forage/master/dispatch/local_workers.h"
#include "forage/master/optimiser/optimiser.h"
#include "forage/master/run/validation.h"
#include "forage/proto/config_loader.h"
#include "forage/proto/convert.h"
#include "forage/proto/reports.pb.h"
#include "forage/sim_core/genes.h"

extern char** environ;

namespace forage::master {

namespace {

#include "report_template.inc"

constexpr char kDataMarker[] = "/*FORAGE_REPORT_DATA*/";
constexpr char kRefreshMarker[] = "<!--FORAGE_REFRESH-->";
constexpr int kRefreshSeconds = 5;
// A replay larger than this is linked, not embedded (a very long trial).
constexpr size_t kMaxEmbeddedReplayBytes = size_t{12} << 20;

// The linearly interpolated quantile `q` of sorted `values`.
double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return NAN;
  const double at = q * static_cast<double>(sorted.size() - 1);
  const size_t low = static_cast<size_t>(std::floor(at));
  const size_t high = std::min(sorted.size() - 1, low + 1);
  return sorted[low] + (sorted[high] - sorted[low]) * (at - static_cast<double>(low));
}

std::vector<double> GenesOf(const std::string& serialized) {
  pb::Genome genome;
  genome.ParseFromString(serialized);
  double genes[sim::kGenomeSize];
  proto::GenomeToGenes(genome, genes);
  return {genes, genes + sim::kGenomeSize};
}

// Per gene, the population's min, quartiles, median and max per generation.
bool GeneSpread(RunStore& store, int generations, std::string* json, std::string* error) {
  std::vector<std::vector<std::vector<double>>> columns(  // gene, statistic, generation
      sim::kGenomeSize, std::vector<std::vector<double>>(5));
  for (int g = 0; g < generations; ++g) {
    std::vector<EvaluationRecord> records;
    if (!store.LoadEvaluations(g, &records, error)) return false;
    std::vector<std::vector<double>> values(sim::kGenomeSize);
    for (const EvaluationRecord& r : records) {
      const std::vector<double> genes = GenesOf(r.genome);
      for (int i = 0; i < sim::kGenomeSize; ++i) values[static_cast<size_t>(i)].push_back(genes[i]);
    }
    for (size_t i = 0; i < values.size(); ++i) {
      std::sort(values[i].begin(), values[i].end());
      const double q[5] = {0.0, 0.25, 0.5, 0.75, 1.0};
      for (size_t k = 0; k < 5; ++k) columns[i][k].push_back(Quantile(values[i], q[k]));
    }
  }
  std::string out = "[";
  for (size_t i = 0; i < columns.size(); ++i) {
    out += (i > 0 ? ",\n" : "") + json::Object()
                                      .Raw("min", json::Numbers(columns[i][0]))
                                      .Raw("q25", json::Numbers(columns[i][1]))
                                      .Raw("median", json::Numbers(columns[i][2]))
                                      .Raw("q75", json::Numbers(columns[i][3]))
                                      .Raw("max", json::Numbers(columns[i][4]))
                                      .Close();
  }
  *json = out + "]";
  return true;
}

std::string GenerationsJson(const std::vector<GenerationRecord>& history) {
  std::vector<int64_t> generation;
  std::vector<double> best, mean, worst, sd, diversity, best_so_far;
  // A CMA-ES run's: the step size each generation was sampled with, and its
  // distribution's mean (individual 0) gene by gene.
  std::vector<double> sigma;
  std::vector<std::vector<double>> mean_genes(sim::kGenomeSize);
  for (const GenerationRecord& r : history) {
    generation.push_back(r.generation);
    best.push_back(r.best);
    mean.push_back(r.mean);
    worst.push_back(r.worst);
    sd.push_back(r.sd);
    diversity.push_back(r.diversity);
    best_so_far.push_back(r.best_so_far);
    pb::Checkpoint cp;
    CmaEsGeneration cma;
    if (cp.ParseFromString(r.checkpoint) && ReadCmaEsGeneration(cp, r.generation, &cma)) {
      sigma.push_back(cma.sigma);
      double genes[sim::kGenomeSize];
      proto::GenomeToGenes(cma.mean, genes);
      for (int i = 0; i < sim::kGenomeSize; ++i)
        mean_genes[static_cast<size_t>(i)].push_back(genes[i]);
    }
  }
  json::Object out;
  out.Raw("generation", json::Integers(generation))
      .Raw("best", json::Numbers(best))
      .Raw("mean", json::Numbers(mean))
      .Raw("worst", json::Numbers(worst))
      .Raw("sd", json::Numbers(sd))
      .Raw("diversity", json::Numbers(diversity))
      .Raw("best_so_far", json::Numbers(best_so_far));
  if (sigma.size() == history.size() && !sigma.empty()) {
    std::string genes = "[";
    for (int i = 0; i < sim::kGenomeSize; ++i) {
      genes += (i ? "," : "") + json::Numbers(mean_genes[static_cast<size_t>(i)]);
    }
    out.Raw("sigma", json::Numbers(sigma)).Raw("mean_genes", genes + "]");
  }
  return out.Close();
}

// progress.jsonl, the last line of each generation (a resumed session may
// store a generation's line again); lines that do not parse are skipped.
std::string ProgressJson(const std::string& dir) {
  std::map<int, pb::ProgressRecord> by_generation;
  std::ifstream in(std::filesystem::path(dir) / "progress.jsonl");
  for (std::string line; std::getline(in, line);) {
    pb::ProgressRecord record;
    if (google::protobuf::util::JsonStringToMessage(line, &record).ok()) {
      by_generation[record.generation()] = record;
    }
  }
  std::vector<int64_t> generation, workers;
  std::vector<double> rate, elapsed;
  for (const auto& [g, record] : by_generation) {
    generation.push_back(g);
    workers.push_back(record.workers());
    rate.push_back(record.has_evaluations_per_s() ? record.evaluations_per_s() : NAN);
    elapsed.push_back(record.elapsed_s());
  }
  std::vector<double> workers_d(workers.begin(), workers.end());
  return json::Object()
      .Raw("generation", json::Integers(generation))
      .Raw("evaluations_per_s", json::Numbers(rate))
      .Raw("workers", json::Numbers(workers_d))
      .Raw("elapsed_s", json::Numbers(elapsed))
      .Close();
}

std::string ValidationJson(const RunBest& best) {
  std::string candidates = "[";
  for (size_t i = 0; i < best.validation.candidates.size(); ++i) {
    const ValidatedCandidate& v = best.validation.candidates[i];
    candidates += (i > 0 ? ",\n" : "") + json::Object()
                                             .Integer("rank", v.candidate.rank)
                                             .Integer("generation", v.candidate.generation)
                                             .Integer("individual", v.candidate.individual)
                                             .Number("fitness", v.candidate.fitness)
                                             .Bool("validated", v.validated)
                                             .Number("mean", v.mean)
                                             .Number("sd", v.sd)
                                             .Number("ci_low", v.ci95_low)
                                             .Number("ci_high", v.ci95_high)
                                             .Integer("trials", v.trials)
                                             .Close();
  }
  return json::Object()
      .Integer("trials", best.validation_trials)
      .Bool("complete", best.validation.complete)
      .Integer("winner", best.validation.complete ? best.validation.winner : -1)
      .Raw("candidates", candidates + "]")
      .Close();
}

std::string ExportedJson(const RunBest& best) {
  double genes[sim::kGenomeSize];
  proto::GenomeToGenes(best.genome, genes);
  return json::Object()
      .Raw("genome", json::Numbers({genes, genes + sim::kGenomeSize}))
      .Number("fitness", best.fitness)
      .Integer("generation", best.generation)
      .Number("validated_mean", best.validated() ? best.winner().mean : NAN)
      .Text("chosen_by", best.validated() ? "highest validated mean" : "highest GA fitness so far")
      .Close();
}

std::string GenesJson() {
  std::string out = "[";
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    out += (i > 0 ? "," : "") + json::Object()
                                    .Text("name", sim::kGenes[i].name)
                                    .Text("unit", sim::kGenes[i].unit)
                                    .Number("lower", sim::kGenes[i].lower)
                                    .Number("upper", sim::kGenes[i].upper)
                                    .Close();
  }
  return out + "]";
}

// RUN_DIR/replay.html as a JSON string, or null.
std::string ReplayJson(const std::string& dir) {
  std::string text, error;
  const std::string path = (std::filesystem::path(dir) / "replay.html").string();
  if (!std::filesystem::exists(path) ||
      !ReadInputFile(path, &text, &error, kMaxEmbeddedReplayBytes)) {
    return "null";
  }
  return json::String(text);
}

}  // namespace

bool RunReportHtml(RunStore& store, const std::string& dir, std::string* html, std::string* error) {
  RunStore::Snapshot snapshot(store);  // every table as of one moment
  std::vector<GenerationRecord> history;
  if (!store.History(&history, error)) return false;
  if (history.empty()) {
    *error = store.path() + ": no generation is complete yet, so there is nothing to report";
    return false;
  }
  proto::LoadedConfig config;
  std::vector<proto::ConfigError> errors;
  if (!proto::LoadExperimentText(store.info().config_text, store.info().config_name, &config,
                                 &errors)) {
    *error = store.path() + ": the stored config does not load:\n" + proto::FormatErrors(errors);
    return false;
  }
  const GaParams params = RunParams(store, config.proto);
  RunBest best;
  std::string spread;
  if (!FindRunBest(store, params, history, &best, error) ||
      !GeneSpread(store, static_cast<int>(history.size()), &spread, error)) {
    return false;
  }
  const std::string& stop = history.back().stop_reason;
  const bool finished = !stop.empty() && (best.validation_trials == 0 || best.validated());
  const RunInfo& info = store.info();
  json::Object data;
  data.Text("run_id", info.run_id)
      .Text("config_name", info.config_name)
      .Text("config_text", info.config_text)
      .Text("seed", std::to_string(info.seed))  // 64 bits: more than a JavaScript number holds
      .Text("build_id", info.build_id)
      .Text("created_utc", info.created_utc)
      .Text("fitness_noun",
            params.fitness_count == sim::FitnessCount::kPickups ? "pickups" : "deliveries")
      .Bool("finished", finished)
      .Text("stop_reason", stop)
      .Text("optimiser", OptimiserName(params.optimiser))
      .Integer("evaluation_budget", EvaluationBudget(params))
      .Integer("generation_limit", MakeOptimiser(params, info.seed)->GenerationLimit())
      .Integer("population", params.population)
      .Integer("trials", params.trials)
      .Number("diversity_threshold", params.diversity_threshold)
      .Integer("evaluations", store.CountEvaluations())
      .Raw("genes", GenesJson())
      .Raw("generations", GenerationsJson(history))
      .Raw("spread", spread)
      .Raw("progress", ProgressJson(dir))
      .Raw("validation", ValidationJson(best))
      .Raw("exported", ExportedJson(best))
      .Raw("replay_html", finished ? ReplayJson(dir) : "null");
  std::string page = kReportTemplate;
  const size_t refresh = page.find(kRefreshMarker);
  page.replace(refresh, sizeof kRefreshMarker - 1,
               finished ? ""
                        : "<meta http-equiv=\"refresh\" content=\"" +
                              std::to_string(kRefreshSeconds) + "\">");
  const size_t at = page.find(kDataMarker);
  *html = page.substr(0, at) + data.Close() + page.substr(at + sizeof kDataMarker - 1);
  return true;
}

namespace {

// Runs `argv` with its output to `log`; its exit status, or -1 (with *error)
// when it cannot start.
int RunProgram(const std::vector<std::string>& argv, const std::string& log, std::string* error) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    *error = "cannot start " + argv[0] + ": " + std::strerror(spawned);
    return -1;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

bool WriteRunReplay(const RunStore& store, const std::string& dir, std::string* error) {
  const std::string sim = FindBinaryBeside("forage-sim", "FORAGE_SIM");
  if (sim.empty()) {
    *error = "no forage-sim beside forage-master (or $FORAGE_SIM) to write the replay";
    return false;
  }
  const std::filesystem::path run(dir);
  // The run's setting as the store keeps it (overrides applied), in a file
  // of its own for forage-sim to read.
  char config_path[] = "/tmp/forage-replay-config-XXXXXX";
  const int fd = mkstemp(config_path);
  if (fd < 0) {
    *error = std::string("cannot make a temporary file: ") + std::strerror(errno);
    return false;
  }
  const std::string& text = store.info().config_text;
  const bool written = write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  close(fd);
  int code = -1;
  if (written) {
    code = RunProgram({sim, "replay", config_path, "--genome", (run / "best.json").string(),
                       "--out", (run / "replay.html").string()},
                      (run / "replay.log").string(), error);
  } else {
    *error = std::string("cannot write ") + config_path;
  }
  unlink(config_path);
  if (code > 0) {
    *error = sim + " replay exited with " + std::to_string(code) + " (see " +
             (run / "replay.log").string() + ")";
  }
  return code == 0;
}

void RunReportWriter::GenerationDone(const GenerationStats&, double, int, StopReason) { Write(); }

void RunReportWriter::Write() {
  std::string html, error;
  const std::string path = (std::filesystem::path(dir_) / "report.html").string();
  if (!RunReportHtml(store_, dir_, &html, &error) || !WriteOutputFile(path, html, &error)) {
    spdlog::warn("the run report {} was not written: {}", path, error);
  }
}

}  // namespace forage::master
