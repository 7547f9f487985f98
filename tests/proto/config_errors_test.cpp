// A bad experiment config is refused with errors that name the file, the line
// and column where the fault is written, and the field.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "config_test_util.h"
#include "forage/proto/config_loader.h"

namespace forage::proto {
namespace {

using Catch::Matchers::Contains;
using testing::ExperimentErrors;
using testing::FindError;

TEST_CASE("a config error prints as file:line:column: field: message", "[proto][config]") {
  CHECK(ConfigError{"a.textproto", 3, 5, "robots", "must be at least 1"}.ToString() ==
        "a.textproto:3:5: field 'robots': must be at least 1");
  CHECK(ConfigError{"a.textproto", 3, 0, "", "bad"}.ToString() == "a.textproto:3: bad");
  CHECK(ConfigError{"a.textproto", 0, 0, "", "cannot open"}.ToString() ==
        "a.textproto: cannot open");
  CHECK(FormatErrors({{"f", 1, 2, "x", "m"}, {"f", 3, 4, "", "n"}}) ==
        "f:1:2: field 'x': m\nf:3:4: n\n");
}

TEST_CASE("a valid config loads into the structs", "[proto][config]") {
  LoadedConfig loaded;
  std::vector<ConfigError> errors;
  REQUIRE(
      LoadExperimentText("algorithm: CPFA\nrobots: 6\ngenome { pss: 0.25 }\n"
                         "ga { bounds { rsf_upper: 10 } }\n",
                         "test.textproto", &loaded, &errors));
  CHECK(errors.empty());
  CHECK(loaded.trial.algorithm == sim::Algorithm::kCpfa);
  CHECK(loaded.trial.robots == 6);
  CHECK(loaded.genome.pss == 0.25);
  CHECK(loaded.genome.prn == 0.001);  // a gene not written keeps its default
  CHECK(loaded.bounds.upper[4] == 10);
  CHECK(loaded.proto.robots() == 6);
}

TEST_CASE("an unknown field is an error naming file, line and field", "[proto][config]") {
  const auto errors = ExperimentErrors("robots: 4\nmodel {\n  robot_radiuz: 0.1\n}\n");
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].file == "test.textproto");
  CHECK(errors[0].line == 3);
  CHECK(errors[0].column == 3);
  CHECK(errors[0].field == "model.robot_radiuz");
  CHECK_THAT(errors[0].message, Contains("robot_radiuz"));
}

TEST_CASE("a mistyped field gets a suggestion, in a file and in --set", "[proto][config]") {
  const auto in_file = ExperimentErrors("algoritm: MPFA\nga {\n  populaton: 20\n}\n");
  REQUIRE(in_file.size() == 1);  // the parser stops at the first
  CHECK_THAT(in_file[0].message, Contains("(did you mean 'algorithm'?)"));
  const auto nested = ExperimentErrors("ga {\n  populaton: 20\n}\n");
  REQUIRE(nested.size() == 1);
  CHECK_THAT(nested[0].message, Contains("(did you mean 'population'?)"));
  // Nothing near enough: no suggestion.
  const auto far = ExperimentErrors("zzzzzzzz: 1\n");
  REQUIRE(far.size() == 1);
  CHECK_THAT(far[0].message, !Contains("did you mean"));

  LoadedConfig out;
  std::vector<ConfigError> errors;
  REQUIRE_FALSE(LoadExperimentText("algorithm: MPFA\n", "test.textproto", {"ga.populaton=20"}, &out,
                                   &errors));
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].file == "--set ga.populaton=20");
  CHECK_THAT(errors[0].message, Contains("(did you mean 'population'?)"));
  errors.clear();
  REQUIRE_FALSE(
      LoadExperimentText("algorithm: MPFA\n", "test.textproto", {"robotz=3"}, &out, &errors));
  REQUIRE(errors.size() == 1);
  CHECK_THAT(errors[0].message, Contains("(did you mean 'robots'?)"));
}

TEST_CASE("a value of the wrong type is an error naming file, line and field", "[proto][config]") {
  const auto errors = ExperimentErrors("name: \"x\"\nrobots: \"many\"\n");
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].line == 2);
  CHECK(errors[0].column == 9);
  CHECK(errors[0].field == "robots");
  CHECK_THAT(errors[0].message, Contains("integer"));
}

TEST_CASE("a wrong type inside a repeated message names the element", "[proto][config]") {
  const auto errors =
      ExperimentErrors("nest_positions { x: 1 y: 1 }\nnest_positions {\n  x: \"far\"\n}\n");
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].line == 3);
  CHECK(errors[0].field == "nest_positions[1].x");
}

TEST_CASE("a wrong type inside a list names the element", "[proto][config]") {
  const auto errors = ExperimentErrors("nest_positions: [{x: 1 y: 1}, {x: 2 y: true}]\n");
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].line == 1);
  CHECK(errors[0].field == "nest_positions[1].y");
}

TEST_CASE("an unknown enum value is an error naming the field", "[proto][config]") {
  // The parser reports it at the next token, here the next field's name.
  const auto errors = ExperimentErrors("robots: 4\nalgorithm: XPFA\ntargets: 5\n");
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].line == 2);
  CHECK(errors[0].column == 12);
  CHECK(errors[0].field == "algorithm");
  CHECK_THAT(errors[0].message, Contains("XPFA"));
}

TEST_CASE("a field written twice is an error", "[proto][config]") {
  const auto errors = ExperimentErrors("robots: 4\nrobots: 5\n");
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].line == 2);
  CHECK(errors[0].column == 1);
  CHECK(errors[0].field == "robots");
}

TEST_CASE("a syntax error stops loading before validation", "[proto][config]") {
  // robots: 0 would be a validation error; only the missing '}' is reported.
  const auto errors = ExperimentErrors("robots: 0\nmodel {\n  robot_radius: 0.1\n");
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].line == 4);
  CHECK(errors[0].file == "test.textproto");
  CHECK(errors[0].field == "model");
  CHECK_THAT(errors[0].message, Contains("end of file"));
}

TEST_CASE("robots <= 0 is an error at the robots line", "[proto][config]") {
  for (const char* robots : {"0", "-3"}) {
    INFO(robots);
    const auto errors = ExperimentErrors(std::string("name: \"r\"\nrobots: ") + robots + "\n");
    const ConfigError* e = FindError(errors, "robots");
    REQUIRE(e != nullptr);
    CHECK(e->file == "test.textproto");
    CHECK(e->line == 2);
    CHECK(e->column == 1);
    CHECK_THAT(e->ToString(), Contains("test.textproto:2:1: field 'robots': "));
  }
}

TEST_CASE("a nest outside the arena is an error at that nest", "[proto][config]") {
  const auto errors = ExperimentErrors(
      "algorithm: MPFA\n"
      "nest_positions { x: 3.75 y: 3.75 }\n"
      "nest_positions { x: 9 y: 0 }\n");
  const ConfigError* e = FindError(errors, "nest_positions[1]");
  REQUIRE(e != nullptr);
  CHECK(e->line == 3);
  CHECK(e->column == 1);
  CHECK(FindError(errors, "nest_positions[0]") == nullptr);
}

TEST_CASE("a nest outside the arena in a list is an error at the list", "[proto][config]") {
  const auto errors = ExperimentErrors("robots: 4\nnest_positions: [{x: 1 y: 1}, {x: -20 y: 0}]\n");
  const ConfigError* e = FindError(errors, "nest_positions[1]");
  REQUIRE(e != nullptr);
  CHECK(e->line == 2);
}

TEST_CASE("more targets than can be placed is an error at the targets line", "[proto][config]") {
  const auto errors = ExperimentErrors("robots: 4\n\ntargets: 1000000\n");
  const ConfigError* e = FindError(errors, "targets");
  REQUIRE(e != nullptr);
  CHECK(e->line == 3);
}

TEST_CASE("a cluster spacing under 2 radii or a cluster side outside [1, 64] is an error",
          "[proto][config]") {
  const auto errors = ExperimentErrors(
      "robots: 4\n"
      "model {\n"
      "  cluster_spacing_factor: 1.5\n"
      "  cluster_side: 0\n"
      "}\n");
  const ConfigError* spacing = FindError(errors, "model.cluster_spacing_factor");
  REQUIRE(spacing != nullptr);
  CHECK(spacing->line == 3);
  CHECK(spacing->message.find("at least 2") != std::string::npos);
  const ConfigError* side = FindError(errors, "model.cluster_side");
  REQUIRE(side != nullptr);
  CHECK(side->line == 4);
  CHECK(side->message.find("[1, 64]") != std::string::npos);
}

TEST_CASE("a non-positive length is an error where it is written", "[proto][config]") {
  const auto errors = ExperimentErrors(
      "robots: 4\n"
      "model {\n"
      "  robot_radius: 0\n"
      "}\n"
      "length_seconds: -1\n");
  const ConfigError* radius = FindError(errors, "model.robot_radius");
  REQUIRE(radius != nullptr);
  CHECK(radius->line == 3);
  CHECK(radius->column == 3);
  const ConfigError* length = FindError(errors, "length_seconds");
  REQUIRE(length != nullptr);
  CHECK(length->line == 5);
  CHECK(length->column == 1);
  // Sorted in file order.
  for (size_t i = 1; i < errors.size(); ++i) CHECK(errors[i - 1].line <= errors[i].line);
}

TEST_CASE("a fault in a default value points at the enclosing block and says so",
          "[proto][config]") {
  // A tiny arena: the default 256 targets no longer fit. `targets` is not
  // written, so the error is at the top of the file.
  const auto errors = ExperimentErrors("robots: 1\nmodel {\n  arena_size: 1.2\n}\n");
  const ConfigError* e = FindError(errors, "targets");
  REQUIRE(e != nullptr);
  CHECK(e->line == 1);
  CHECK(e->column == 1);
  CHECK_THAT(e->message, Contains("default"));
}

TEST_CASE("a genome outside its bounds is an error at the gene", "[proto][config]") {
  const auto errors = ExperimentErrors("robots: 4\ngenome { pss: 1.5 rsf: -1 }\n");
  const ConfigError* pss = FindError(errors, "genome.pss");
  REQUIRE(pss != nullptr);
  CHECK(pss->line == 2);
  CHECK(pss->column == 10);
  const ConfigError* rsf = FindError(errors, "genome.rsf");
  REQUIRE(rsf != nullptr);
  CHECK(rsf->column == 19);
}

TEST_CASE("the genome is checked against the GA bounds of the file", "[proto][config]") {
  const auto errors = ExperimentErrors("ga {\n  bounds { pss_upper: 0.3 }\n}\n");
  // The default genome's pss (0.504) is above the written bound.
  const ConfigError* e = FindError(errors, "genome.pss");
  REQUIRE(e != nullptr);
  CHECK(e->line == 1);
  CHECK_THAT(e->message, Contains("default"));
}

TEST_CASE("a lower bound at or above its upper bound is an error", "[proto][config]") {
  const auto errors =
      ExperimentErrors("ga {\n  bounds {\n    rpd_lower: 0.5\n    rpd_upper: 0.5\n  }\n}\n");
  const ConfigError* e = FindError(errors, "ga.bounds.rpd_lower");
  REQUIRE(e != nullptr);
  CHECK(e->line == 3);
  CHECK(e->column == 5);

  const auto only_upper = ExperimentErrors("ga { bounds { rsf_upper: -2 } }\n");
  CHECK(FindError(only_upper, "ga.bounds.rsf_upper") != nullptr);
}

TEST_CASE("GA settings out of range are errors at their lines", "[proto][config]") {
  const auto errors = ExperimentErrors(
      "ga {\n"
      "  population: 1\n"
      "  generations: -1\n"
      "  trials: 0\n"
      "  crossover_swap_probability: 1.5\n"
      "  mutation_probability: nan\n"
      "  mutation_sd_fraction: -0.1\n"
      "  elites: 3\n"
      "  convergence_ratio: 2\n"
      "  tournament_size: 0\n"
      "  init_rpd_rate: 0\n"
      "}\n");
  const char* fields[] = {"ga.population",
                          "ga.generations",
                          "ga.trials",
                          "ga.crossover_swap_probability",
                          "ga.mutation_probability",
                          "ga.mutation_sd_fraction",
                          "ga.elites",
                          "ga.convergence_ratio",
                          "ga.tournament_size",
                          "ga.init_rpd_rate"};
  int line = 2;
  for (const char* field : fields) {
    INFO(field);
    const ConfigError* e = FindError(errors, field);
    REQUIRE(e != nullptr);
    CHECK(e->line == line++);
  }
}

TEST_CASE("trials below one is an error", "[proto][config]") {
  const auto errors = ExperimentErrors("trials: 0\n");
  const ConfigError* e = FindError(errors, "trials");
  REQUIRE(e != nullptr);
  CHECK(e->line == 1);
}

TEST_CASE("nest positions given to a CPFA are an error", "[proto][config]") {
  const auto errors = ExperimentErrors("algorithm: CPFA\nnest_positions { x: 1 y: 1 }\n");
  const ConfigError* e = FindError(errors, "nest_positions");
  REQUIRE(e != nullptr);
  CHECK(e->line == 2);
}

TEST_CASE("a config file's errors name the file's path", "[proto][config]") {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("forage_proto_config_errors_test_" + std::to_string(::getpid()) + ".textproto");
  std::ofstream(path) << "# a comment line\nrobots: 0\n";
  LoadedConfig loaded;
  std::vector<ConfigError> errors;
  CHECK_FALSE(LoadExperimentFile(path.string(), &loaded, &errors));
  std::filesystem::remove(path);
  const ConfigError* e = FindError(errors, "robots");
  REQUIRE(e != nullptr);
  CHECK(e->file == path.string());
  CHECK(e->line == 2);
}

TEST_CASE("a missing config file is one error naming the path", "[proto][config]") {
  LoadedConfig loaded;
  std::vector<ConfigError> errors;
  CHECK_FALSE(LoadExperimentFile("/nonexistent/forage.textproto", &loaded, &errors));
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].file == "/nonexistent/forage.textproto");
  CHECK(errors[0].line == 0);
  CHECK_THAT(errors[0].message, Contains("cannot open"));
}

TEST_CASE("a failed load leaves the output unchanged", "[proto][config]") {
  LoadedConfig loaded;
  loaded.trial.robots = 77;
  std::vector<ConfigError> errors;
  CHECK_FALSE(LoadExperimentText("robots: 0\n", "t", &loaded, &errors));
  CHECK(loaded.trial.robots == 77);
}

TEST_CASE("a message that did not come from text is validated with fields but no lines",
          "[proto][config]") {
  pb::ExperimentConfig config;
  config.set_robots(0);
  LoadedConfig loaded;
  std::vector<ConfigError> errors;
  CHECK_FALSE(LoadExperimentMessage(config, "wire", &loaded, &errors));
  const ConfigError* e = FindError(errors, "robots");
  REQUIRE(e != nullptr);
  CHECK(e->line == 0);
  CHECK(e->ToString().rfind("wire: field 'robots': ", 0) == 0);

  config.set_robots(3);
  errors.clear();
  CHECK(LoadExperimentMessage(config, "wire", &loaded, &errors));
  CHECK(loaded.trial.robots == 3);
}

TEST_CASE("CMA-ES settings out of range are errors naming their field", "[proto][config]") {
  const struct {
    const char* setting;
    const char* field;
    const char* message;
  } cases[] = {
      {"initial_sigma: 0", "optimiser.cma_es.initial_sigma", "must be within (0, 1] (got 0)"},
      {"initial_sigma: nan", "optimiser.cma_es.initial_sigma", "must be within (0, 1]"},
      {"population: 1", "optimiser.cma_es.population", "must be within [2, 100000] (got 1)"},
      {"max_restarts: -1", "optimiser.cma_es.max_restarts", "must be within [0, 1000]"},
      {"population_growth: 0.5", "optimiser.cma_es.population_growth", "must be within [1, 100]"},
      {"evaluations: -5", "optimiser.cma_es.evaluations", "must be >= 0 (got -5)"},
  };
  for (const auto& c : cases) {
    INFO(c.setting);
    const auto errors = ExperimentErrors(std::string("name: \"c\"\noptimiser {\n  kind: CMA_ES\n  "
                                                     "cma_es { ") +
                                         c.setting + " }\n}\n");
    const ConfigError* e = FindError(errors, c.field);
    REQUIRE(e != nullptr);
    CHECK_THAT(e->ToString(), Contains(c.message));
  }
  // Within range, and the GA's defaults beside: no error.
  CHECK(ExperimentErrors("name: \"c\"\noptimiser { kind: CMA_ES cma_es { population: 12 "
                         "initial_sigma: 0.2 evaluations: 500 } }\n")
            .empty());
}

}  // namespace
}  // namespace forage::proto
