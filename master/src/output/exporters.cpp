#include "forage/master/output/exporters.h"

#include <cstdio>
#include <cstdlib>

#include "forage/common/decimal.h"
#include "forage/master/optimiser/optimiser.h"
#include "forage/master/run/evolution.h"
#include "forage/master/run/validation.h"
#include "forage/proto/argos_element.h"
#include "forage/proto/argos_experiment.h"
#include "forage/proto/config_loader.h"
#include "forage/proto/forage.pb.h"
#include "forage/proto/json_document.h"
#include "forage/proto/reports.pb.h"
#include "forage/proto/wire.pb.h"

namespace forage::master {

namespace {

// A genome's genes in the gene table's order (forage/sim_core/genes.h).
struct Genes {
  double value[sim::kGenomeSize];
};

Genes GenesOf(const pb::Genome& genome) {
  Genes genes;
  proto::GenomeToGenes(genome, genes.value);
  return genes;
}

// Numbers in their shortest round-trip form, as in every other export.
std::string Num(double v) { return common::ShortestDecimal(v); }

// What an export of the best genome needs: the best itself (validation.h),
// the run's progress and its config.
struct Best {
  RunBest run;
  int generations_done = 0;
  std::string stop_reason;
  proto::LoadedConfig config;  // the config the store keeps
};

bool FindBest(RunStore& store, std::vector<GenerationRecord>* history, Best* best,
              std::string* error) {
  if (!store.History(history, error)) return false;
  if (history->empty()) {
    *error = store.path() + ": no generation is complete yet, so there is no best genome";
    return false;
  }
  best->generations_done = static_cast<int>(history->size());
  best->stop_reason = history->back().stop_reason;
  std::vector<proto::ConfigError> errors;
  if (!proto::LoadExperimentText(store.info().config_text, store.info().config_name, &best->config,
                                 &errors)) {
    *error = store.path() + ": the stored config does not load:\n" + proto::FormatErrors(errors);
    return false;
  }
  return FindRunBest(store, RunParams(store, best->config.proto), *history, &best->run, error);
}

std::string Provenance(const RunStore& store, const Best& best) {
  std::string out = "forage run " + store.info().run_id + " (" + store.info().config_name +
                    ", seed " + std::to_string(store.info().seed);
  for (const std::string& b : store.info().other_builds) out += "; continued by build " + b;
  out += "): ";
  const RunBest& b = best.run;
  if (!b.validated()) {
    return out + "best of generation " + std::to_string(b.generation) + ", fitness " +
           common::ShortestDecimal(b.fitness);
  }
  const ValidatedCandidate& w = b.winner();
  char figures[160];
  std::snprintf(figures, sizeof figures, "%.3f %s per trial on %d fresh placements%s", w.mean,
                sim::FitnessCountNoun(store.info().fitness_count), w.trials, CiText(w).c_str());
  return out + "the validated best of the run's " + std::to_string(b.validation.candidates.size()) +
         " best genomes (generation " + std::to_string(b.generation) + ", GA fitness " +
         common::ShortestDecimal(b.fitness) + "): " + figures;
}

std::string Json(const RunStore& store, const Best& best) {
  const RunInfo& info = store.info();
  pb::BestGenome out;
  out.set_schema(proto::kBestSchema);
  const RunBest& b = best.run;
  *out.mutable_genome() = b.genome;
  const int usv = sim::GeneIndex("usv");
  // The double ARGoS reads from the XML exports' attribute (a plain product
  // in double precision can be one ulp off it).
  out.set_usv_degrees(
      std::strtod(proto::GeneToArgos(usv, GenesOf(b.genome).value[usv]).c_str(), nullptr));
  out.set_fitness(b.fitness);
  out.set_fitness_count(sim::FitnessCountNoun(store.info().fitness_count));
  out.set_generation(b.generation);
  pb::BestGenome::Provenance* p = out.mutable_provenance();
  p->set_run_id(info.run_id);
  p->set_config_name(info.config_name);
  p->set_seed(info.seed);
  p->set_build_id(info.build_id);
  for (const std::string& other : info.other_builds) p->add_other_builds(other);
  p->set_generations_completed(best.generations_done);
  p->set_stop_reason(best.stop_reason);
  p->set_config(info.config_text);
  out.set_selected_by(b.validated() ? "validation" : "fitness");
  if (b.validation_pending()) out.set_validation_pending(true);
  if (b.validated()) {
    pb::BestGenome::Validation* v = out.mutable_validation();
    v->set_trials(b.validation_trials);
    v->set_winner(b.validation.winner);
    for (const ValidatedCandidate& c : b.validation.candidates) {
      pb::BestGenome::Candidate* o = v->add_candidates();
      o->set_rank(c.candidate.rank);
      o->set_generation(c.candidate.generation);
      o->set_individual(c.candidate.individual);
      o->set_fitness(c.candidate.fitness);
      o->mutable_genome()->ParseFromString(c.candidate.genome);
      o->set_trials(c.trials);
      o->set_mean(c.mean);
      if (c.trials > 1) o->set_sd(c.sd);
      if (c.has_ci()) {
        o->set_ci95_low(c.ci95_low);
        o->set_ci95_high(c.ci95_high);
      }
    }
  }
  return proto::ToJsonDocument(out);
}

// A CMA-ES run's columns of a generation (its checkpoint's): evaluations,
// sampling step size, start, and the genes of the distribution's mean
// (individual 0); "" for a GA generation.
std::string CmaEsColumns(const GenerationRecord& r) {
  pb::Checkpoint cp;
  CmaEsGeneration cma;
  if (!cp.ParseFromString(r.checkpoint) || !ReadCmaEsGeneration(cp, r.generation, &cma)) {
    return "";
  }
  std::string out = "," + std::to_string(cma.evaluations) + "," + Num(cma.sigma) + "," +
                    std::to_string(cma.restart);
  for (double v : GenesOf(cma.mean).value) out.append(",").append(Num(v));
  return out;
}

std::string Csv(const std::vector<GenerationRecord>& history) {
  std::string out =
      "generation,best,mean,worst,sd,diversity,best_individual,best_so_far,"
      "best_so_far_generation";
  for (const sim::GeneInfo& gene : sim::kGenes) out.append(",").append(gene.name);
  const bool cma_es = !history.empty() && !CmaEsColumns(history.front()).empty();
  if (cma_es) {
    out += ",evaluations,sigma,restart";
    for (const sim::GeneInfo& gene : sim::kGenes) out.append(",mean_").append(gene.name);
  }
  out += "\n";
  for (const GenerationRecord& r : history) {
    pb::Genome g;
    g.ParseFromString(r.best_genome);
    out += std::to_string(r.generation) + "," + Num(r.best) + "," + Num(r.mean) + "," +
           Num(r.worst) + "," + Num(r.sd) + "," + Num(r.diversity) + "," +
           std::to_string(r.best_individual) + "," + Num(r.best_so_far) + "," +
           std::to_string(r.best_so_far_generation);
    const Genes genes = GenesOf(g);
    for (double v : genes.value) out.append(",").append(Num(v));
    if (cma_es) out += CmaEsColumns(r);
    out += "\n";
  }
  return out;
}

// Where a genome exported for CPFA-ARGoS will not behave there as it did in
// forage, as notes for the file's comment ("" when there is nothing to say).
std::string CpfaArgosNotes(const proto::LoadedConfig& config) {
  const sim::TrialConfig& t = config.trial;
  std::string notes;
  const sim::ModelProfile profile = t.model.profile;
  if (profile == sim::ModelProfile::kSpec) {
    notes +=
        ". NOTE: evolved under profile SPEC, forage's reference model, which overpredicts "
        "CPFA-ARGoS's counts 1.6-5.9 times on the calibration genomes (docs/fidelity.md): the "
        "genome's fitness will not carry "
        "over, and its ranking may not; for genomes meant for CPFA-ARGoS, evolve with model { "
        "profile: CPFA_ARGOS }";
  } else if (sim::IsIantProfile(profile)) {
    notes += ". NOTE: evolved under profile " +
             pb::ModelProfile_Name(config.proto.model().profile()) +
             " (the paper's own code), whose decisions and pheromone clock differ from "
             "CPFA-ARGoS's (every half second, decay per second): the genome behaves differently "
             "there";
  }
  if (t.algorithm == sim::Algorithm::kMpfa) {
    notes +=
        ". NOTE: CPFA-ARGoS's master loop functions have one nest, at the origin, and ignore "
        "NestPosition_i (its multi-nest variants read them): the MPFA setting does not carry "
        "over to them";
  }
  if (sim::NestRadius(t) != 0.25) {
    notes +=
        ". NOTE: CPFA-ARGoS's master loop functions fix the nest radius at 0.25 m and "
        "ignore NestRadius (this run's nests: " +
        common::ShortestDecimal(sim::NestRadius(t)) + " m)";
  }
  if (t.model.ticks_per_second < 2) {
    notes +=
        ". NOTE: CPFA-ARGoS needs 2 ticks per second or more (it divides by half the tick "
        "rate): this file will not run";
  } else if (t.model.ticks_per_second % 2 != 0) {
    notes += ". NOTE: at an odd tick rate CPFA-ARGoS's half-second steps are " +
             std::to_string(t.model.ticks_per_second / 2) + " ticks";
  }
  return notes;
}

// The same for iAnt-ARGoS's MPFA element, which is the genome only.
std::string IantMpfaNotes(const proto::LoadedConfig& config) {
  const sim::TrialConfig& t = config.trial;
  std::string notes =
      ". The genome only: iAnt-ARGoS's MPFA takes the arena, its four nests, the targets and "
      "the robots from the experiment file this element goes into";
  if (t.model.profile != sim::ModelProfile::kIantArgosMpfa) {
    notes += ". NOTE: evolved under profile " +
             pb::ModelProfile_Name(config.proto.model().profile()) +
             "; iAnt-ARGoS's MPFA tests PSS and PRN every 5 s and reads RateOfPheromoneDecay per "
             "5-s unit, so the genome behaves differently there (evolve with model { profile: "
             "IANT_ARGOS_MPFA } for it)";
  }
  return notes;
}

std::string Argos(const RunStore& store, const Best& best, const ExportStyle& style) {
  const Genes genes = GenesOf(best.run.genome);
  if (style.argos_element == ArgosElement::kIantMpfa) {
    return proto::XmlComment(Provenance(store, best) + "; UninformedSearchVariation in degrees" +
                             IantMpfaNotes(best.config)) +
           "\n<MPFA" + proto::ArgosGeneAttributes(genes.value) + "/>\n";
  }
  return proto::XmlComment(Provenance(store, best) +
                           ". CPFA-ARGoS's loop functions for the setting it was evolved in; "
                           "UninformedSearchVariation in degrees" +
                           CpfaArgosNotes(best.config)) +
         "\n" + proto::CpfaArgosLoopFunctions(best.config.trial, genes.value, "");
}

std::string ArgosExperiment(const RunStore& store, const Best& best) {
  return proto::CpfaArgosExperiment(
      best.config.trial, GenesOf(best.run.genome).value, proto::ArgosRandomSeed(store.info().seed),
      Provenance(store, best) + ". Run from the CPFA-ARGoS directory: argos3 -c THIS_FILE" +
          CpfaArgosNotes(best.config));
}

// One row per stored evaluation: where it is, its genes, its fitness and the
// sample standard deviation of its trials' deliveries, who computed it and
// how long it took. Numbers in their shortest round-trip form.
bool Evaluations(RunStore& store, std::string* out, std::string* error) {
  const sim::FitnessCount count = store.info().fitness_count;  // as RunParams gives it
  StoreScan scan;
  if (!store.Scan(&scan, error)) return false;
  std::string csv = "generation,individual";
  for (const sim::GeneInfo& gene : sim::kGenes) csv.append(",").append(gene.name);
  csv += ",fitness,trial_sd,worker,seconds\n";
  for (const EvaluationRecord& r : scan.evaluations) {
    pb::Genome g;
    pb::TrialMetricsList trials;
    g.ParseFromString(r.genome);
    trials.ParseFromString(r.trials);
    csv += std::to_string(r.generation) + "," + std::to_string(r.individual);
    for (double v : GenesOf(g).value) csv.append(",").append(common::ShortestDecimal(v));
    // Empty with fewer than two trials.
    const std::string sd =
        trials.trials_size() >= 2 ? common::ShortestDecimal(FitnessSd(trials, count)) : "";
    // A worker name is a sanitised host name: no commas or quotes to escape
    // but for safety any comma becomes a space.
    std::string worker = r.worker;
    for (char& c : worker) {
      if (c == ',' || c == '"' || c == '\n') c = ' ';
    }
    csv += "," + common::ShortestDecimal(r.fitness) + "," + sd + "," + worker + "," +
           common::ShortestDecimal(r.seconds) + "\n";
  }
  *out = std::move(csv);
  return true;
}

// One row per trial of every stored evaluation, with its seed and what it
// measured (the per-robot, per-nest and per-minute figures stay in run.db).
bool Trials(RunStore& store, std::string* out, std::string* error) {
  StoreScan scan;
  if (!store.Scan(&scan, error)) return false;
  std::string csv =
      "generation,individual,trial,seed,deliveries,pickups,collision_s,travel_s,search_s,"
      "robot_count,length_s\n";
  for (const EvaluationRecord& r : scan.evaluations) {
    pb::TrialMetricsList trials;
    if (!trials.ParseFromString(r.trials)) {
      *error = store.path() + ": the trials of generation " + std::to_string(r.generation) +
               ", individual " + std::to_string(r.individual) + " are unreadable";
      return false;
    }
    for (int i = 0; i < trials.trials_size(); ++i) {
      const pb::TrialMetrics& t = trials.trials(i);
      csv += std::to_string(r.generation) + "," + std::to_string(r.individual) + "," +
             std::to_string(i) + "," + std::to_string(t.seed()) + "," +
             std::to_string(t.deliveries()) + "," + std::to_string(t.pickups()) + "," +
             Num(t.collision_seconds()) + "," + Num(t.travel_seconds()) + "," +
             Num(t.search_seconds()) + "," + std::to_string(t.robot_count()) + "," +
             Num(t.length_seconds()) + "\n";
    }
  }
  *out = std::move(csv);
  return true;
}

}  // namespace

bool ParseExportFormat(const std::string& name, ExportFormat* out) {
  if (name == "json")
    *out = ExportFormat::kJson;
  else if (name == "csv")
    *out = ExportFormat::kCsv;
  else if (name == "argos")
    *out = ExportFormat::kArgos;
  else if (name == "argos-experiment")
    *out = ExportFormat::kArgosExperiment;
  else if (name == "evaluations")
    *out = ExportFormat::kEvaluations;
  else if (name == "trials")
    *out = ExportFormat::kTrials;
  else
    return false;
  return true;
}

const char* DefaultExportName(ExportFormat format) {
  switch (format) {
    case ExportFormat::kJson:
      return "best.json";
    case ExportFormat::kCsv:
      return "history.csv";
    case ExportFormat::kArgos:
      return "best.argos.xml";
    case ExportFormat::kArgosExperiment:
      return "best.experiment.argos";
    case ExportFormat::kEvaluations:
      return "evaluations.csv";
    case ExportFormat::kTrials:
      return "trials.csv";
  }
  return "export";
}

bool Export(RunStore& store, ExportFormat format, const ExportStyle& style, std::string* out,
            std::string* error) {
  // Every evaluation, of complete generations or not.
  if (format == ExportFormat::kEvaluations) return Evaluations(store, out, error);
  if (format == ExportFormat::kTrials) return Trials(store, out, error);
  std::vector<GenerationRecord> history;
  Best best;
  if (!FindBest(store, &history, &best, error)) return false;
  switch (format) {
    case ExportFormat::kJson:
      *out = Json(store, best);
      break;
    case ExportFormat::kCsv:
      *out = Csv(history);
      break;
    case ExportFormat::kArgos:
      *out = Argos(store, best, style);
      break;
    case ExportFormat::kArgosExperiment:
      *out = ArgosExperiment(store, best);
      break;
    case ExportFormat::kEvaluations:
    case ExportFormat::kTrials:
      break;  // above
  }
  return true;
}

}  // namespace forage::master
