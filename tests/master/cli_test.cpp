// forage-master's commands as a user meets them: the exports parse as JSON,
// XML and CSV and agree with each other; evolve will not overwrite a run; and
// resume / status / export reject what is not a run directory with a clear
// message and exit code 2, touching nothing.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <sqlite3.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "evolution_runs.h"
#include "forage/proto/config_loader.h"
#include "forage/sim_core/rng.h"

namespace forage::testing {
namespace {

namespace fs = std::filesystem;

constexpr double kRadToDeg = 57.29577951308232;
const char* const kGenes[] = {"pss", "prn", "usv", "risd", "rsf", "rlp", "rpd"};
const char* const kArgosAttributes[] = {"ProbabilityOfSwitchingToSearching",
                                        "ProbabilityOfReturningToNest",
                                        "UninformedSearchVariation",
                                        "RateOfInformedSearchDecay",
                                        "RateOfSiteFidelity",
                                        "RateOfLayingPheromone",
                                        "RateOfPheromoneDecay"};

double ToDouble(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  REQUIRE(end != s.c_str());
  REQUIRE(*end == '\0');
  return v;
}

// Every file under `dir` (recursively) with its bytes.
std::map<std::string, std::string> Snapshot(const std::string& dir) {
  std::map<std::string, std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::recursive_directory_iterator(dir, ec)) {
    if (entry.is_regular_file()) files[entry.path().string()] = ReadFile(entry.path().string());
  }
  return files;
}

// Runs a finished tiny evolution of `config` in DIR/run, with `flags` added.
std::string FinishedRun(const TempDir& tmp, const std::string& config,
                        const std::vector<std::string>& flags = {}) {
  const std::string dir = tmp / "run";
  std::vector<std::string> args = {MasterBinary(),    "evolve", config, "--run-dir", dir,
                                   "--local-workers", "1"};
  args.insert(args.end(), flags.begin(), flags.end());
  const RunOutput r = RunCommand(args, tmp / "evolve");
  INFO(r.Describe());
  REQUIRE(r.code() == 0);
  return dir;
}

// DIR/best.json, parsed.
google::protobuf::Struct BestJson(const std::string& dir) {
  google::protobuf::Struct best;
  REQUIRE(google::protobuf::util::JsonStringToMessage(ReadFile(dir + "/best.json"), &best).ok());
  return best;
}

TEST_CASE("the exports parse as JSON, ARGoS XML and CSV and agree with each other",
          "[master][integration][export]") {
  const auto [config, element] = GENERATE(
      std::make_pair(std::string("tests/data/tiny_evolution.textproto"), std::string("MPFA")),
      std::make_pair(std::string("tests/data/tiny_cpfa.textproto"), std::string("CPFA")));
  INFO("config " << config);
  TempDir tmp("export");
  const std::string dir = FinishedRun(tmp, SourcePath(config));

  const RunOutput json =
      RunCommand({MasterBinary(), "export", dir, "--format", "json"}, tmp / "export-json");
  const RunOutput csv =
      RunCommand({MasterBinary(), "export", dir, "--format", "csv"}, tmp / "export-csv");
  const RunOutput argos =
      RunCommand({MasterBinary(), "export", dir, "--format", "argos"}, tmp / "export-argos");
  INFO(json.Describe() << csv.Describe() << argos.Describe());
  REQUIRE(json.code() == 0);
  REQUIRE(csv.code() == 0);
  REQUIRE(argos.code() == 0);
  // What evolve wrote is what export prints.
  CHECK(json.out == ReadFile(dir + "/best.json"));
  CHECK(csv.out == ReadFile(dir + "/history.csv"));
  CHECK(argos.out == ReadFile(dir + "/best.argos.xml"));

  // --out writes the same bytes to a file.
  const std::string out_file = tmp / "exported.json";
  const RunOutput to_file = RunCommand(
      {MasterBinary(), "export", dir, "--format", "json", "--out", out_file}, tmp / "export-out");
  REQUIRE(to_file.code() == 0);
  CHECK(to_file.out.empty());
  CHECK(ReadFile(out_file) == json.out);

  // CSV: a header and one row per generation, each with every column.
  const std::vector<std::string> lines = Split(csv.out, '\n');
  REQUIRE(static_cast<int>(lines.size()) == 1 + kTinyGenerations);
  const std::vector<std::string> header = Split(lines[0], ',');
  REQUIRE(header.size() == 16);
  CHECK(header[0] == "generation");
  for (int i = 0; i < 7; ++i) CHECK(header[static_cast<size_t>(9 + i)] == kGenes[i]);
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 1; i < lines.size(); ++i) {
    rows.push_back(Split(lines[i], ','));
    REQUIRE(rows.back().size() == header.size());
    CHECK(rows.back()[0] == std::to_string(i - 1));
  }

  // JSON: the seven genes, the fitness, the generation it was found in.
  google::protobuf::Struct parsed;
  const auto status = google::protobuf::util::JsonStringToMessage(json.out, &parsed);
  INFO(status.ToString());
  REQUIRE(status.ok());
  const auto& fields = parsed.fields();
  REQUIRE(fields.count("genome") == 1);
  const auto& genome = fields.at("genome").struct_value().fields();
  CHECK(genome.size() == 7);
  double genes[7];
  for (int i = 0; i < 7; ++i) {
    INFO("gene " << kGenes[i]);
    REQUIRE(genome.count(kGenes[i]) == 1);
    REQUIRE(genome.at(kGenes[i]).kind_case() == google::protobuf::Value::kNumberValue);
    genes[i] = genome.at(kGenes[i]).number_value();
  }
  REQUIRE(fields.count("fitness") == 1);
  REQUIRE(fields.count("generation") == 1);
  // The exported genome is the validation's winner: the candidates are the
  // run's best distinct genomes by GA fitness (the first the best so far of
  // the last row), each validated on the same fresh placements, and the
  // winner has the highest validated mean.
  REQUIRE(fields.at("selected_by").string_value() == "validation");
  const auto& validation = fields.at("validation").struct_value().fields();
  CHECK(validation.at("trials").number_value() == kTinyValidationTrials);
  const auto& candidates = validation.at("candidates").list_value().values();
  REQUIRE(candidates.size() == kTinyValidationCandidates);
  const std::vector<std::string>& last = rows.back();
  double best_mean = -1, previous_fitness = 1e300;
  int winner = -1;
  for (int rank = 0; rank < static_cast<int>(candidates.size()); ++rank) {
    const auto& c = candidates[static_cast<size_t>(rank)].struct_value().fields();
    CHECK(c.at("rank").number_value() == rank);
    const double fitness = c.at("fitness").number_value();
    CHECK(fitness <= previous_fitness);
    previous_fitness = fitness;
    if (rank == 0) CHECK(fitness == ToDouble(last[7]));
    CHECK(c.at("ci95_low").number_value() <= c.at("mean").number_value());
    CHECK(c.at("mean").number_value() <= c.at("ci95_high").number_value());
    if (c.at("mean").number_value() > best_mean) {
      best_mean = c.at("mean").number_value();
      winner = rank;
    }
  }
  CHECK(validation.at("winner").number_value() == winner);
  const auto& won = candidates[static_cast<size_t>(winner)].struct_value().fields();
  CHECK(fields.at("fitness").number_value() == won.at("fitness").number_value());
  CHECK(fields.at("generation").number_value() == won.at("generation").number_value());
  const int best_generation = static_cast<int>(fields.at("generation").number_value());
  REQUIRE(best_generation >= 0);
  REQUIRE(best_generation < kTinyGenerations);
  const auto& won_genome = won.at("genome").struct_value().fields();
  for (int i = 0; i < 7; ++i) {
    INFO("gene " << kGenes[i]);
    CHECK(genes[i] == won_genome.at(kGenes[i]).number_value());
  }
  CHECK(fields.at("provenance").struct_value().fields().at("seed").string_value() == "7");
  CHECK(fields.at("schema").string_value() == "forage.best/1");

  // ARGoS: CPFA-ARGoS's <loop_functions> holding the genome as <CPFA> with the
  // seven attributes (USV in degrees) and PrintFinalScore, for MPFA runs too,
  // parsed by a real XML parser; --argos-element MPFA gives the bare <MPFA>.
  const auto genome_element = [&](const std::string& xml_text, const std::string& name) {
    const std::string xml_file = tmp / (name + ".xml");
    WriteFile(xml_file, xml_text);
    const RunOutput xml =
        RunCommand({"/usr/bin/python3", "-c",
                    "import sys, xml.etree.ElementTree as ET\n"
                    "root = ET.parse(sys.argv[1]).getroot()\n"
                    "print(root.tag)\n"
                    "e = next(e for e in root.iter() if e.tag in ('CPFA', 'MPFA'))\n"
                    "print(e.tag)\n"
                    "for k, v in sorted(e.attrib.items()): print(k + '=' + v)\n",
                    xml_file},
                   tmp / ("python-" + name));
    INFO(xml.Describe());
    REQUIRE(xml.code() == 0);
    return Split(xml.out, '\n');
  };
  const RunOutput iant =
      RunCommand({MasterBinary(), "export", dir, "--format", "argos", "--argos-element", "MPFA"},
                 tmp / "export-iant");
  REQUIRE(iant.code() == 0);
  const std::vector<std::string> iant_lines = genome_element(iant.out, "iant");
  REQUIRE(iant_lines.size() == 9u);  // root = element, element, seven genes
  CHECK(iant_lines[0] == "MPFA");
  const std::vector<std::string> xml_lines = genome_element(argos.out, "cpfa-argos");
  REQUIRE(xml_lines.size() == 10u);  // root, element, seven genes, PrintFinalScore
  CHECK(xml_lines[0] == "loop_functions");
  CHECK(xml_lines[1] == "CPFA");
  CHECK(argos.out.find(element == "MPFA" ? "NestPosition_3=" : "FoodItemCount=") !=
        std::string::npos);
  // Its comment says where the genome will not behave in CPFA-ARGoS as here:
  // an MPFA setting (CPFA-ARGoS has one nest), and the CPFA's SPEC nest of
  // 0.5 m (CPFA-ARGoS fixes 0.25 m).
  CHECK(argos.out.find(element == "MPFA" ? "have one nest, at the origin"
                                         : "fix the nest radius at 0.25 m") != std::string::npos);
  // The element for iAnt-ARGoS's MPFA says it is the genome only, from a SPEC run.
  CHECK(iant.out.find("The genome only") != std::string::npos);
  CHECK(iant.out.find("evolved under profile SPEC") != std::string::npos);
  std::map<std::string, std::string> attributes;
  for (size_t i = 2; i < xml_lines.size(); ++i) {
    const size_t eq = xml_lines[i].find('=');
    REQUIRE(eq != std::string::npos);
    attributes[xml_lines[i].substr(0, eq)] = xml_lines[i].substr(eq + 1);
  }
  for (int i = 0; i < 7; ++i) {
    INFO("attribute " << kArgosAttributes[i]);
    REQUIRE(attributes.count(kArgosAttributes[i]) == 1);
    const double expected = i == 2 ? genes[i] * kRadToDeg : genes[i];
    CHECK(std::fabs(ToDouble(attributes[kArgosAttributes[i]]) - expected) <=
          1e-13 * std::fabs(expected));
  }
  CHECK(attributes["PrintFinalScore"] == "1");
  // best.json's usv_degrees is the double ARGoS reads from that attribute.
  CHECK(fields.at("usv_degrees").number_value() ==
        ToDouble(attributes["UninformedSearchVariation"]));
  // And back: read as a genome file, the element is the exported genome bit for bit.
  sim::Genome from_xml;
  std::vector<proto::ConfigError> errors;
  REQUIRE(proto::LoadGenomeFile(dir + "/best.argos.xml", &from_xml, &errors));
  const double back[7] = {from_xml.pss, from_xml.prn, from_xml.usv, from_xml.risd,
                          from_xml.rsf, from_xml.rlp, from_xml.rpd};
  for (int i = 0; i < 7; ++i) {
    INFO("gene " << kGenes[i]);
    CHECK(back[i] == genes[i]);
  }
  const RunOutput rerun = RunCommand({BinaryPath("forage-sim"), "run", SourcePath(config),
                                      "--genome", dir + "/best.argos.xml", "--trials", "1"},
                                     tmp / "rerun");
  INFO(rerun.Describe());
  CHECK(rerun.code() == 0);

  // The whole experiment file: what evolve wrote, well-formed, and read back
  // as a genome file it is the exported genome bit for bit.
  const RunOutput experiment = RunCommand(
      {MasterBinary(), "export", dir, "--format", "argos-experiment"}, tmp / "export-experiment");
  REQUIRE(experiment.code() == 0);
  CHECK(experiment.out == ReadFile(dir + "/best.experiment.argos"));
  const std::vector<std::string> experiment_lines = genome_element(experiment.out, "experiment");
  REQUIRE(experiment_lines.size() == 10u);
  CHECK(experiment_lines[0] == "argos-configuration");
  CHECK(experiment_lines[1] == "CPFA");
  sim::Genome from_experiment;
  REQUIRE(proto::LoadGenomeFile(dir + "/best.experiment.argos", &from_experiment, &errors));
  CHECK(from_experiment.pss == genes[0]);
  CHECK(from_experiment.usv == genes[2]);
  CHECK(from_experiment.rpd == genes[6]);

  // status reads the same finished run.
  const RunOutput status_out = RunCommand({MasterBinary(), "status", dir}, tmp / "status");
  INFO(status_out.Describe());
  CHECK(status_out.code() == 0);
  CHECK(status_out.out.find("finished after generation " + std::to_string(kTinyGenerations - 1)) !=
        std::string::npos);
}

// Runs `sql` on the SQLite database at `path` (made if missing; no master may
// hold it) and returns the first column of its first row as text ("" when
// there is none).
std::string RunSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open(path.c_str(), &db) == SQLITE_OK);
  std::string first;
  char* message = nullptr;
  const int rc = sqlite3_exec(
      db, sql.c_str(),
      [](void* out, int columns, char** values, char**) {
        auto* text = static_cast<std::string*>(out);
        if (text->empty() && columns > 0 && values[0] != nullptr) *text = values[0];
        return 0;
      },
      &first, &message);
  INFO((message ? message : ""));
  sqlite3_free(message);
  sqlite3_close(db);
  REQUIRE(rc == SQLITE_OK);
  return first;
}

TEST_CASE("a run seed given with --seed is stored in the run's config, after every --set",
          "[master][integration][export]") {
  TempDir tmp("seed-flag");
  const std::string dir = FinishedRun(
      tmp, kTinyConfig, {"--set", "seed=5", "--seed", "4294967296", "--set", "ga.generations=1"});
  const google::protobuf::Struct best = BestJson(dir);
  const auto& provenance = best.fields().at("provenance").struct_value().fields();
  CHECK(provenance.at("seed").string_value() == "4294967296");
  // The stored config, run again as it stands, is the same run.
  const std::string config = provenance.at("config").string_value();
  INFO(config);
  CHECK(config.find("seed: 4294967296") != std::string::npos);
  CHECK(config.find("seed: 5") == std::string::npos);
  CHECK(config.find("seed: 7") == std::string::npos);  // the file's
}

TEST_CASE("a validation of one trial reports its mean without an interval",
          "[master][integration][export]") {
  TempDir tmp("one-validation-trial");
  const std::string dir = FinishedRun(tmp, kTinyConfig, {"--set", "ga.validation_trials=1"});
  // A t interval of one value does not exist; it used to be reported as
  // [mean, mean].
  CHECK(ReadFile(dir + "/master.log").find("wins with") != std::string::npos);
  CHECK(ReadFile(dir + "/master.log").find("CI") == std::string::npos);
  const google::protobuf::Struct best = BestJson(dir);
  const auto& validation = best.fields().at("validation").struct_value().fields();
  CHECK(validation.at("trials").number_value() == 1);
  for (const auto& candidate : validation.at("candidates").list_value().values()) {
    const auto& c = candidate.struct_value().fields();
    CHECK(c.count("mean") == 1);
    CHECK(c.count("sd") == 0);
    CHECK(c.count("ci95_low") == 0);
    CHECK(c.count("ci95_high") == 0);
  }
  const RunOutput json = RunCommand({MasterBinary(), "status", dir, "--json"}, tmp / "json");
  REQUIRE(json.code() == 0);
  CHECK(json.out.find("validated_mean") != std::string::npos);
  CHECK(json.out.find("ci95") == std::string::npos);
  const RunOutput text = RunCommand({MasterBinary(), "status", dir}, tmp / "text");
  REQUIRE(text.code() == 0);
  CHECK(text.out.find("on 1 fresh placements") != std::string::npos);
  CHECK(text.out.find("CI") == std::string::npos);
}

TEST_CASE("a run that scores pickups stores and verifies every fitness as mean pickups",
          "[master][integration][export]") {
  TempDir tmp("pickups");
  const std::string dir = tmp / "run";
  const RunOutput evolve =
      RunCommand({MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--local-workers", "1",
                  "--set", "model.fitness_count=PICKUPS"},
                 tmp / "evolve");
  INFO(evolve.Describe());
  REQUIRE(evolve.code() == 0);
  const RunOutput verify = RunCommand({MasterBinary(), "verify", dir}, tmp / "verify");
  INFO(verify.Describe());
  CHECK(verify.code() == 0);

  const RunOutput evaluations = RunCommand(
      {MasterBinary(), "export", dir, "--format", "evaluations"}, tmp / "export-evaluations");
  const RunOutput trials =
      RunCommand({MasterBinary(), "export", dir, "--format", "trials"}, tmp / "export-trials");
  INFO(evaluations.Describe() << trials.Describe());
  REQUIRE(evaluations.code() == 0);
  REQUIRE(trials.code() == 0);
  // Per evaluation, its trials' deliveries and pickups in trial order.
  std::map<std::string, std::vector<std::pair<int, int>>> counts;
  const std::vector<std::string> trial_lines = Split(trials.out, '\n');
  for (size_t i = 1; i < trial_lines.size(); ++i) {
    const std::vector<std::string> f = Split(trial_lines[i], ',');
    REQUIRE(f.size() == 11);
    counts[f[0] + "," + f[1]].emplace_back(std::stoi(f[4]), std::stoi(f[5]));
  }
  const std::vector<std::string> lines = Split(evaluations.out, '\n');
  REQUIRE(lines.size() > 1);
  int differs_from_deliveries = 0;
  for (size_t i = 1; i < lines.size(); ++i) {
    INFO(lines[i]);
    const std::vector<std::string> f = Split(lines[i], ',');
    REQUIRE(f.size() == 13);
    const auto& trial_counts = counts.at(f[0] + "," + f[1]);
    REQUIRE(static_cast<int>(trial_counts.size()) == kTinyTrials);
    double deliveries = 0, pickups = 0;
    for (const auto& [d, p] : trial_counts) {
      deliveries += d;
      pickups += p;
    }
    const double fitness = ToDouble(f[9]);
    CHECK(fitness == pickups / kTinyTrials);
    differs_from_deliveries += fitness != deliveries / kTinyTrials;
    double sum2 = 0;  // the trial_sd column: the sample sd of the pickups
    for (const auto& [d, p] : trial_counts) sum2 += (p - fitness) * (p - fitness);
    CHECK(ToDouble(f[10]) == Approx(std::sqrt(sum2 / (kTinyTrials - 1))).margin(1e-12));
  }
  // Robots still carrying at the end: the counts differ, so the checks above can fail.
  CHECK(differs_from_deliveries > 0);

  // status and the exports name the count.
  const RunOutput status = RunCommand({MasterBinary(), "status", dir}, tmp / "status");
  const RunOutput status_json =
      RunCommand({MasterBinary(), "status", dir, "--json"}, tmp / "status-json");
  const RunOutput argos =
      RunCommand({MasterBinary(), "export", dir, "--format", "argos"}, tmp / "export-argos");
  INFO(status.Describe() << status_json.Describe());
  CHECK(status.out.find(" pickups per trial on ") != std::string::npos);
  CHECK(status_json.out.find("\"fitness_count\": \"pickups\"") != std::string::npos);
  CHECK(argos.out.find(" pickups per trial on ") != std::string::npos);

  // The run keeps the count it was made with. A store without it (as made
  // before the count existed) is read as scoring deliveries, so verify now
  // finds every stored fitness off.
  CHECK(RunSql(dir + "/run.db", "SELECT fitness_count FROM run_info") == "PICKUPS");
  RunSql(dir + "/run.db", "DELETE FROM run WHERE key = 'fitness_count'");
  const RunOutput as_old = RunCommand({MasterBinary(), "verify", dir}, tmp / "verify-old");
  INFO(as_old.Describe());
  CHECK(as_old.code() == 1);
  CHECK(as_old.out.find("stored fitness") != std::string::npos);
}

TEST_CASE("evolve refuses a directory that already holds a run and leaves it byte-identical",
          "[master][integration][cli]") {
  TempDir tmp("existing");
  const std::string dir = FinishedRun(tmp, kTinyConfig);
  const auto before = Snapshot(dir);
  REQUIRE(before.count(dir + "/run.db") == 1);

  const RunOutput again =
      RunCommand({MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--local-workers", "1"},
                 tmp / "again");
  INFO(again.Describe());
  CHECK(again.code() == 2);
  CHECK(again.err.find("already exists") != std::string::npos);
  CHECK(Snapshot(dir) == before);
}

TEST_CASE("export refuses an --out that would replace a file of the run and leaves the run intact",
          "[master][integration][cli]") {
  TempDir tmp("export-out");
  const std::string dir = FinishedRun(tmp, kTinyConfig);
  const auto before = Snapshot(dir);
  for (const std::string& out : {dir + "/run.db", dir + "/lock", dir + "/master.log",
                                 dir + "/keys/master.key_secret", dir + "/keys/new"}) {
    const RunOutput r = RunCommand(
        {MasterBinary(), "export", dir, "--format", "json", "--out", out}, tmp / "export");
    INFO(r.Describe());
    CHECK(r.code() == 2);
    CHECK(r.err.find("--out " + out + " would") != std::string::npos);
  }
  CHECK(Snapshot(dir) == before);
  const RunOutput verify = RunCommand({MasterBinary(), "verify", dir}, tmp / "verify");
  INFO(verify.Describe());
  CHECK(verify.code() == 0);

  // A flag that would do nothing is refused too.
  const RunOutput element =
      RunCommand({MasterBinary(), "export", dir, "--format", "csv", "--argos-element", "MPFA"},
                 tmp / "export");
  INFO(element.Describe());
  CHECK(element.code() == 2);
  CHECK(element.err.find("--argos-element applies to --format argos only") != std::string::npos);

  // An export may replace an earlier export, in the run directory or elsewhere.
  for (const std::string& out : {dir + "/best.json", tmp / "best.json"}) {
    const RunOutput r = RunCommand(
        {MasterBinary(), "export", dir, "--format", "json", "--out", out}, tmp / "export");
    INFO(r.Describe());
    CHECK(r.code() == 0);
    CHECK(ReadFile(out).find("\"fitness\"") != std::string::npos);
  }
}

TEST_CASE("a finished run whose exports cannot be written says so and exits 1",
          "[master][integration][cli]") {
  TempDir tmp("exports-fail");
  const std::string dir = FinishedRun(tmp, kTinyConfig);
  fs::remove(dir + "/best.json");
  fs::create_directories(dir + "/best.json/in-the-way");  // a directory where the file goes
  const RunOutput r =
      RunCommand({MasterBinary(), "resume", dir, "--local-workers", "1"}, tmp / "resume");
  INFO(r.Describe());
  CHECK(r.code() == 1);
  CHECK(r.err.find("could not write " + dir + "/best.json") != std::string::npos);
  CHECK(r.err.find("its exports could not all be written") != std::string::npos);
  CHECK(r.out.find("finished: best genome in") == std::string::npos);
  // The others were written, and nothing was left half-done beside them.
  CHECK(FileExists(dir + "/best.argos.xml"));
  for (const auto& entry : fs::directory_iterator(dir)) {
    CHECK(entry.path().filename().string().find(".tmp.") == std::string::npos);
  }
}

TEST_CASE(
    "evolve prints one progress line per generation and status prints the same history and "
    "the best genome",
    "[master][integration][cli]") {
  TempDir tmp("progress");
  const std::string dir = FinishedRun(tmp, kTinyConfig);
  const std::string progress = ReadFile(tmp / "evolve.out");
  const std::regex line_re(
      R"(generation +(\d+)/3  best +([0-9.]+)  mean +([0-9.]+)  diversity ([0-9.]+)  best so far +)"
      R"([0-9.]+ +[0-9.]+ evals/s  (\d+) worker\(s\)  ETA [^\n]+)");
  std::vector<std::smatch> lines;
  for (auto it = std::sregex_iterator(progress.begin(), progress.end(), line_re);
       it != std::sregex_iterator(); ++it) {
    lines.push_back(*it);
  }
  INFO(progress);
  REQUIRE(lines.size() == kTinyGenerations);
  for (int g = 0; g < kTinyGenerations; ++g) {
    CHECK(std::stoi(lines[g][1]) == g);
    CHECK(std::stoi(lines[g][5]) == 1);  // one local worker
  }
  CHECK(lines.back().str().find("(generation limit)") != std::string::npos);

  const RunOutput status = RunCommand({MasterBinary(), "status", dir}, tmp / "status");
  INFO(status.Describe());
  REQUIRE(status.code() == 0);
  CHECK(status.out.find("population 8, at most 3 generations after the initial one, 2 trials") !=
        std::string::npos);
  // One history row per generation, with the best, mean and diversity the
  // progress line printed.
  for (int g = 0; g < kTinyGenerations; ++g) {
    const std::regex row_re("\\n +" + std::to_string(g) + " +" + lines[g][2].str() + " +" +
                            lines[g][3].str() + " +" + lines[g][4].str() + " +[0-9.]+\\n");
    INFO("generation " << g);
    CHECK(std::regex_search(status.out, row_re));
  }
  // The best genome line agrees with the JSON export.
  const RunOutput json =
      RunCommand({MasterBinary(), "export", dir, "--format", "json"}, tmp / "json");
  REQUIRE(json.code() == 0);
  google::protobuf::Struct best;
  REQUIRE(google::protobuf::util::JsonStringToMessage(json.out, &best).ok());
  char fitness[32];
  std::snprintf(fitness, sizeof fitness, "%.3f", best.fields().at("fitness").number_value());
  CHECK(status.out.find(std::string("best genome (fitness ") + fitness + ", generation ") !=
        std::string::npos);
}

TEST_CASE("an evolve whose endpoint cannot be bound leaves no run behind, so it can be retried",
          "[master][integration][cli]") {
  TempDir tmp("unbound");
  const std::string dir = tmp / "run";
  const RunOutput refused =
      RunCommand({MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--local-workers", "1",
                  "--bind", "tcp://256.1.1.1:1", "--insecure"},
                 tmp / "refused");
  INFO(refused.Describe());
  CHECK(refused.code() == 2);
  CHECK(refused.err.find("cannot bind tcp://256.1.1.1:1") != std::string::npos);
  for (const char* name : {"run.db", "run.db-wal", "run.db-shm", "endpoint"}) {
    INFO(name);
    CHECK_FALSE(FileExists(dir + "/" + name));
  }
  // A port in use is said so, with the way out.
  zmq::context_t ctx;
  zmq::socket_t holder(ctx, zmq::socket_type::router);
  holder.bind("tcp://127.0.0.1:*");
  const std::string taken = holder.get(zmq::sockopt::last_endpoint);
  const RunOutput in_use = RunCommand({MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir,
                                       "--local-workers", "1", "--bind", taken},
                                      tmp / "in-use");
  INFO(in_use.Describe());
  CHECK(in_use.code() == 2);
  CHECK(in_use.err.find("Address already in use (another process") != std::string::npos);
  CHECK_FALSE(FileExists(dir + "/run.db"));
  // The same command with an endpoint that binds runs to the end.
  FinishedRun(tmp, kTinyConfig);
  CHECK(FileExists(dir + "/best.json"));
}

// A stand-in for forage-worker at TMP/name: it answers --version with
// `version_line` and otherwise exits 1 at once.
std::string FakeWorker(const TempDir& tmp, const std::string& name,
                       const std::string& version_line) {
  const std::string path = tmp / name;
  WriteFile(path, "#!/bin/sh\nif [ \"$1\" = --version ]; then echo '" + version_line +
                      "'; exit 0; fi\nexit 1\n");
  std::filesystem::permissions(path, std::filesystem::perms::owner_all);
  return path;
}

// The line the real forage-worker answers --version with.
std::string RealWorkerVersion(const TempDir& tmp) {
  const RunOutput v = RunCommand({WorkerBinary(), "--version"}, tmp / "version");
  REQUIRE(v.code() == 0);
  return v.out.substr(0, v.out.find('\n'));
}

TEST_CASE("evolve stops with a message, not a hang, when its local workers keep dying",
          "[master][integration][cli]") {
  TempDir tmp("dying-workers");
  const std::string dir = tmp / "run";
  // A "worker" of this build that exits at once: every restart dies too,
  // until the limit.
  const std::string worker = FakeWorker(tmp, "dying-worker", RealWorkerVersion(tmp));
  const RunOutput r = RunCommand({"/usr/bin/env", "FORAGE_WORKER=" + worker, MasterBinary(),
                                  "evolve", kTinyConfig, "--run-dir", dir, "--local-workers", "2"},
                                 tmp / "evolve");
  INFO(r.Describe());
  REQUIRE(r.status.has_value());  // it ended by itself
  CHECK(r.code() == 1);
  CHECK(r.err.find("every local worker has died and none will be restarted") != std::string::npos);
  CHECK(r.err.find("forage-master resume " + dir) != std::string::npos);
  // The run it started stays, to be resumed once workers can run.
  CHECK(FileExists(dir + "/run.db"));
}

TEST_CASE("evolve refuses local workers of another build before starting any",
          "[master][integration][cli]") {
  TempDir tmp("other-build-workers");
  const std::string dir = tmp / "run";
  // Before the check, such workers were refused at their hello and
  // restarted until the 20 restarts ran out, and the message blamed dying
  // workers.
  const std::string other = FakeWorker(tmp, "other-worker", "forage-worker 0.0.0-other-Release");
  const std::string mute = FakeWorker(tmp, "mute-worker", "");
  for (const std::string& worker : {other, mute}) {
    INFO(worker);
    const RunOutput r =
        RunCommand({"/usr/bin/env", "FORAGE_WORKER=" + worker, MasterBinary(), "evolve",
                    kTinyConfig, "--run-dir", dir, "--local-workers", "2"},
                   tmp / "evolve");
    INFO(r.Describe());
    CHECK(r.code() == 1);
    if (worker == other) {
      CHECK(r.err.find(other + " is build 0.0.0-other-Release and this forage-master is build") !=
            std::string::npos);
    } else {
      CHECK(r.err.find(mute + " --version did not answer as a forage-worker does") !=
            std::string::npos);
    }
    CHECK(r.err.find("restarted") == std::string::npos);
    // Nothing was evaluated: the same command, corrected, can be given again.
    CHECK_FALSE(FileExists(dir + "/run.db"));
  }
}

// Makes DIR/run.db an SQLite database of someone else's.
void WriteForeignSqlite(const std::string& path) {
  RunSql(path,
         "CREATE TABLE notes (id INTEGER PRIMARY KEY, text TEXT); INSERT INTO notes (text) "
         "VALUES ('not a run');");
}

TEST_CASE(
    "resume, status and export reject a missing, corrupt or foreign run store with exit "
    "code 2",
    "[master][integration][cli]") {
  const std::string command = GENERATE(as<std::string>{}, "resume", "status", "export");
  const std::string kind = GENERATE(as<std::string>{}, "missing", "corrupt", "foreign");
  INFO(command << " on a " << kind << " run store");
  TempDir tmp("bad-store");
  const std::string dir = tmp / "run";
  std::string expected;
  if (kind == "missing") {
    expected = "does not exist";
  } else {
    fs::create_directories(dir);
    if (kind == "corrupt") {
      sim::Rng rng(99);
      std::string garbage(8192, '\0');
      for (char& c : garbage) c = static_cast<char>(rng.NextU64() & 0xff);
      WriteFile(dir + "/run.db", garbage);
      expected = "not an SQLite database";
    } else {
      WriteForeignSqlite(dir + "/run.db");
      expected = "not a forage run store";
    }
  }
  const auto before = Snapshot(tmp.path());

  std::vector<std::string> argv = {MasterBinary(), command, dir};
  if (command == "export") argv.insert(argv.end(), {"--format", "json"});
  if (command == "resume") argv.insert(argv.end(), {"--local-workers", "1"});
  const RunOutput r = RunCommand(argv, tmp / "command");
  INFO(r.Describe());
  CHECK(r.code() == 2);
  CHECK(r.err.find(dir + "/run.db") != std::string::npos);
  CHECK(r.err.find(expected) != std::string::npos);
  // Nothing was created or changed (the logs of the command aside).
  auto after = Snapshot(tmp.path());
  after.erase(tmp / "command.out");
  after.erase(tmp / "command.err");
  CHECK(after == before);
  CHECK(FileExists(dir) == (kind != "missing"));
}

}  // namespace
}  // namespace forage::testing
