#include "status_command.h"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>
#include <vector>

#include "forage/common/exit_codes.h"
#include "forage/master/optimiser/optimiser.h"
#include "forage/master/run/evolution.h"
#include "forage/master/run/validation.h"
#include "forage/master/store/run_lock.h"
#include "forage/master/store/run_store.h"
#include "forage/proto/convert.h"
#include "forage/proto/json_document.h"
#include "forage/proto/reports.pb.h"
#include "open_run.h"

namespace forage::master {

namespace {

// Consecutive failed reads after which `--follow` gives up.
constexpr int kMaxFailedReads = 5;

// One summary per stored generation into `out`; returns the size of the
// generation after the last one (its checkpoint's next generation).
int AddGenerations(const std::vector<GenerationRecord>& history, pb::RunStatus* out) {
  int next_size = 0;
  for (const GenerationRecord& r : history) {
    pb::GenerationSummary* g = out->add_generations();
    pb::Checkpoint cp;
    if (cp.ParseFromString(r.checkpoint)) {
      g->set_evaluations(cp.population_size());
      next_size = cp.next_population_size();
      if (CmaEsGeneration cma; ReadCmaEsGeneration(cp, r.generation, &cma)) {
        g->set_sigma(cma.sigma);
        g->set_restart(cma.restart);
      }
    }
    g->set_generation(r.generation);
    g->set_best(r.best);
    g->set_mean(r.mean);
    g->set_worst(r.worst);
    g->set_sd(r.sd);
    g->set_diversity(r.diversity);
    g->set_best_so_far(r.best_so_far);
    g->set_best_so_far_generation(r.best_so_far_generation);
  }
  return next_size;
}

// Reads the whole state of the run in `dir`; false (the problem printed)
// with the exit code in *code.
bool ReadStatus(const std::string& dir, pb::RunStatus* out, int* code) {
  std::unique_ptr<RunStore> store;
  proto::LoadedConfig config;
  if (!OpenRun(dir, /*read_only=*/true, &store, &config)) {
    *code = kExitBadInput;
    return false;
  }
  const RunStore::Snapshot snapshot(*store);  // the history and counts of one moment
  std::vector<GenerationRecord> history;
  std::string error;
  if (!store->History(&history, &error)) {
    std::cerr << "forage-master: " << error << "\n";
    *code = kExitRuntime;
    return false;
  }
  const RunInfo& info = store->info();
  const GaParams params = RunParams(*store, config.proto);
  out->Clear();
  out->set_schema(proto::kStatusSchema);
  out->set_run_id(info.run_id);
  out->set_config_name(info.config_name);
  out->set_seed(info.seed);
  out->set_build_id(info.build_id);
  for (const std::string& b : info.other_builds) out->add_other_builds(b);
  out->set_created_utc(info.created_utc);
  out->set_fitness_count(sim::FitnessCountNoun(params.fitness_count));
  out->set_population(params.population);
  out->set_generation_limit(params.generations);
  out->set_trials(params.trials);
  out->set_optimiser(OptimiserName(params.optimiser));
  out->set_evaluation_budget(EvaluationBudget(params));
  out->set_evaluations(store->CountEvaluations());
  int next_size = AddGenerations(history, out);  // of the generation after the last stored one
  const bool generations_done = !history.empty() && !history.back().stop_reason.empty();
  out->set_stop_reason(generations_done ? history.back().stop_reason : "");
  if (!generations_done) {
    const int next = history.empty() ? 0 : history.back().generation + 1;
    std::vector<EvaluationRecord> partial;
    if (!store->LoadEvaluations(next, &partial, &error)) {
      std::cerr << "forage-master: " << error << "\n";
      *code = kExitRuntime;
      return false;
    }
    out->set_in_progress_generation(next);
    out->set_in_progress_stored(static_cast<int32_t>(partial.size()));
    if (history.empty()) {
      std::unique_ptr<Optimiser> first = MakeOptimiser(params, info.seed);
      first->Start();
      next_size = static_cast<int>(first->Ask().size());
    }
    out->set_in_progress_size(next_size);
  }
  out->set_validation_trials(ValidationTrials(*store, params));
  if (history.empty()) {
    out->set_finished(false);
    return true;
  }
  RunBest best;
  if (!FindRunBest(*store, params, history, &best, &error)) {
    std::cerr << "forage-master: " << error << "\n";
    *code = kExitRuntime;
    return false;
  }
  out->set_finished(generations_done && !best.validation_pending());
  if (generations_done && best.validation_trials > 0) {
    out->set_validation_candidates(static_cast<int32_t>(best.validation.candidates.size()));
    int stored = 0;
    for (const ValidatedCandidate& v : best.validation.candidates) stored += v.validated;
    out->set_validation_stored(stored);
  }
  *out->mutable_best_genome() = best.genome;
  out->set_best_fitness(best.fitness);
  out->set_best_generation(best.generation);
  out->set_selected_by(best.validated() ? "validation" : "fitness");
  if (best.validated()) {
    out->set_validated_mean(best.winner().mean);
    if (best.winner().has_ci()) {
      out->set_validated_ci95_low(best.winner().ci95_low);
      out->set_validated_ci95_high(best.winner().ci95_high);
    }
  }
  return true;
}

bool IsCmaEs(const pb::RunStatus& s) { return s.optimiser() == "CMA-ES"; }

std::string GenerationRow(const pb::RunStatus& s, const pb::GenerationSummary& g) {
  char line[128];
  int n = std::snprintf(line, sizeof line, "%10d %10.3f %10.3f %10.4f %12.3f", g.generation(),
                        g.best(), g.mean(), g.diversity(), g.best_so_far());
  if (IsCmaEs(s)) {
    std::snprintf(line + n, sizeof line - static_cast<size_t>(n), " %8d %8.4f %7d", g.evaluations(),
                  g.sigma(), g.restart());
  }
  return std::string(line) + "\n";
}

// The state line and the best genome: what follows the table.
std::string Footer(const pb::RunStatus& s) {
  char line[256];
  std::string out;
  if (s.finished()) {
    std::snprintf(line, sizeof line, "finished after generation %d: %s\n",
                  s.generations(s.generations_size() - 1).generation(), s.stop_reason().c_str());
  } else if (!s.stop_reason().empty()) {
    std::snprintf(line, sizeof line,
                  "in progress: validation, %d of %d candidates validated on %d fresh "
                  "placements\n",
                  s.validation_stored(), s.validation_candidates(), s.validation_trials());
  } else {
    std::snprintf(line, sizeof line, "in progress: generation %d, %d of %d evaluations stored\n",
                  s.in_progress_generation(), s.in_progress_stored(), s.in_progress_size());
  }
  out += line;
  if (!s.has_best_genome()) return out;
  double genes[sim::kGenomeSize];
  proto::GenomeToGenes(s.best_genome(), genes);
  std::snprintf(line, sizeof line, "best genome (fitness %.3f, generation %d", s.best_fitness(),
                s.best_generation());
  out += line;
  if (s.selected_by() == "validation") {
    std::snprintf(line, sizeof line,
                  "; validated best of %d: %.3f %s per trial on %d fresh placements",
                  s.validation_candidates(), s.validated_mean(), s.fitness_count().c_str(),
                  s.validation_trials());
    out += line;
    if (s.has_validated_ci95_low()) {
      std::snprintf(line, sizeof line, ", 95 %% CI [%.3f, %.3f]", s.validated_ci95_low(),
                    s.validated_ci95_high());
      out += line;
    }
  }
  out += "):";
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    const sim::GeneInfo& gene = sim::kGenes[i];
    std::snprintf(line, sizeof line, " %s %.6g", gene.name, genes[i]);
    out += line;
    // A gene whose ARGoS unit differs (USV) is shown in both: "usv 0.1222 rad (7.002 deg)".
    if (gene.argos_unit[0] != '\0') {
      std::snprintf(line, sizeof line, " %s (%.3f %s)", gene.unit, genes[i] * gene.argos_scale,
                    gene.argos_unit);
      out += line;
    }
  }
  return out + "\n";
}

std::string Header(const pb::RunStatus& s) {
  char line[512];
  std::snprintf(line, sizeof line, "run %s: %s, seed %llu, build %s, created %s\n",
                s.run_id().c_str(), s.config_name().c_str(),
                static_cast<unsigned long long>(s.seed()), s.build_id().c_str(),
                s.created_utc().c_str());
  std::string out = line;
  for (const std::string& b : s.other_builds()) out += "continued by build " + b + "\n";
  if (IsCmaEs(s)) {
    std::snprintf(line, sizeof line,
                  "CMA-ES, %lld of a budget of %lld evaluations stored, %d trials\n"
                  "%10s %10s %10s %10s %12s %8s %8s %7s\n",
                  static_cast<long long>(s.evaluations()),
                  static_cast<long long>(s.evaluation_budget()), s.trials(), "generation", "best",
                  "mean", "diversity", "best so far", "genomes", "sigma", "restart");
  } else {
    std::snprintf(line, sizeof line,
                  "population %d, at most %d generations after the initial one, %d trials\n"
                  "%10s %10s %10s %10s %12s\n",
                  s.population(), s.generation_limit(), s.trials(), "generation", "best", "mean",
                  "diversity", "best so far");
  }
  return out + line;
}

std::string Text(const pb::RunStatus& s) {
  std::string out = Header(s);
  for (const pb::GenerationSummary& g : s.generations()) out += GenerationRow(s, g);
  return out + Footer(s);
}

void Print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);  // a follower's reader (a pipe, a dashboard) sees each line at once
}

}  // namespace

int StatusCommand(const StatusOptions& o) {
  pb::RunStatus status;
  int code = kExitOk;
  // Tested before the read, as --follow does below.
  const bool master_running = RunDirLock::Held(o.run_dir);
  if (!ReadStatus(o.run_dir, &status, &code)) return code;
  if (!o.follow) {
    std::string text = o.json ? proto::ToJsonDocument(status) : Text(status);
    if (!o.json && !status.finished() && !master_running) {
      text +=
          "no master is running it (it stopped before the run finished); continue it with: "
          "forage-master resume " +
          o.run_dir + "\n";
    }
    Print(text);  // in one piece: a reader such as `grep -q` may stop at the first match
    return kExitOk;
  }
  // Following: the table so far (or a JSON line), then one row (or line) per
  // generation as it is stored (and per validated candidate), and the footer
  // when the run has finished.
  Print(o.json ? proto::ToJsonLine(status) : Header(status));
  if (!o.json) {
    for (const pb::GenerationSummary& g : status.generations()) Print(GenerationRow(status, g));
    if (!status.finished()) Print(Footer(status));
  }
  int shown = status.generations_size();
  int validated = status.validation_stored();
  int failed_reads = 0;
  bool footer_shown = true;  // the footer printed last describes the state read last
  while (!status.finished()) {
    std::this_thread::sleep_for(std::chrono::duration<double>(o.poll_seconds));
    // Tested before the read: a master that finishes between the two leaves
    // a finished store, which ends the loop below all the same.
    const bool still_running = RunDirLock::Held(o.run_dir);
    pb::RunStatus next;
    int read_code = kExitOk;
    if (!ReadStatus(o.run_dir, &next, &read_code)) {
      // A reader may meet the store mid-write (busy for longer than its
      // timeout): try again a few times before giving up.
      if (++failed_reads >= kMaxFailedReads) return read_code;
      continue;
    }
    failed_reads = 0;
    status = std::move(next);
    const bool news = status.generations_size() != shown ||
                      status.validation_stored() != validated || status.finished();
    if (news && o.json) Print(proto::ToJsonLine(status));
    if (news && !o.json) {
      for (int i = shown; i < status.generations_size(); ++i) {
        Print(GenerationRow(status, status.generations(i)));
      }
    }
    if (news) footer_shown = false;
    shown = status.generations_size();
    validated = status.validation_stored();
    if (!status.finished() && !still_running) {
      if (!o.json && !footer_shown) Print(Footer(status));
      std::cerr << "forage-master: no master is running " << o.run_dir
                << " (it stopped before the run finished); continue it with: forage-master "
                   "resume "
                << o.run_dir << "\n";
      return kExitRuntime;
    }
  }
  if (!o.json) Print(Footer(status));
  return kExitOk;
}

}  // namespace forage::master
