// Genome files: a text proto or JSON (bare genes, or wrapped as best.json is),
// checked against bounds, with errors at the gene's line.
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
using testing::FindError;

struct GenomeLoad {
  bool ok = false;
  sim::Genome genome;
  std::vector<ConfigError> errors;
};

GenomeLoad Load(std::string_view text, const sim::GenomeBounds& bounds = {}) {
  GenomeLoad result;
  result.ok = LoadGenomeText(text, "genome.json", bounds, &result.genome, &result.errors);
  return result;
}

TEST_CASE("a text proto genome file loads", "[proto][genome]") {
  const GenomeLoad r = Load(
      "# evolved\npss: 0.25\nprn: 0.01\nusv: 0.5\nrisd: 1\n"
      "rsf: 2\nrlp: 3\nrpd: 0.125\n");
  INFO(FormatErrors(r.errors));
  REQUIRE(r.ok);
  CHECK(r.genome.pss == 0.25);
  CHECK(r.genome.prn == 0.01);
  CHECK(r.genome.usv == 0.5);
  CHECK(r.genome.risd == 1);
  CHECK(r.genome.rsf == 2);
  CHECK(r.genome.rlp == 3);
  CHECK(r.genome.rpd == 0.125);
}

TEST_CASE("a genome file that sets no gene is refused, not run as the default genome",
          "[proto][genome]") {
  for (const std::string_view text :
       {"", "\n", "# only a comment\n", "{}", " { } ", R"({"genome": {}, "fitness": 3})"}) {
    INFO("'" << text << "'");
    const GenomeLoad r = Load(text);
    CHECK_FALSE(r.ok);
    REQUIRE(r.errors.size() == 1);
    CHECK_THAT(r.errors[0].message, Contains("sets no gene"));
  }
  // One gene is enough; the others keep their defaults.
  const GenomeLoad one = Load("pss: 0.75\n");
  INFO(FormatErrors(one.errors));
  REQUIRE(one.ok);
  CHECK(one.genome.pss == 0.75);
  CHECK(one.genome.prn == sim::Genome{}.prn);
}

TEST_CASE("a JSON genome of bare genes loads", "[proto][genome]") {
  const GenomeLoad r = Load(R"({"pss": 0.25, "prn": 0.01, "usv": 0.5, "risd": 1,
                               "rsf": 2, "rlp": 3, "rpd": 0.125})");
  INFO(FormatErrors(r.errors));
  REQUIRE(r.ok);
  CHECK(r.genome.pss == 0.25);
  CHECK(r.genome.rpd == 0.125);
}

TEST_CASE("a wrapped JSON genome loads and other top-level keys are ignored", "[proto][genome]") {
  const GenomeLoad r = Load(R"({"fitness": 123.5, "generation": 7,
    "genome": {"pss": 0.1, "prn": 0.002, "usv": 0.3, "risd": 0.4, "rsf": 5, "rlp": 6,
               "rpd": 0.07}})");
  INFO(FormatErrors(r.errors));
  REQUIRE(r.ok);
  CHECK(r.genome.pss == 0.1);
  CHECK(r.genome.prn == 0.002);
  CHECK(r.genome.rpd == 0.07);
}

TEST_CASE("a JSON genome keeps every bit of its genes", "[proto][genome]") {
  const GenomeLoad r =
      Load(R"({"genome": {"pss": 0.50444072480000001, "usv": 0.12217304763960307}})");
  REQUIRE(r.ok);
  CHECK(r.genome.pss == 0.50444072480000001);
  CHECK(r.genome.usv == 0.12217304763960307);
}

TEST_CASE("an absent gene takes the default genome's value", "[proto][genome]") {
  const GenomeLoad r = Load(R"({"pss": 0.9})");
  REQUIRE(r.ok);
  CHECK(r.genome.pss == 0.9);
  CHECK(r.genome.prn == sim::Genome{}.prn);
}

TEST_CASE("a gene outside the bounds is an error at its line", "[proto][genome]") {
  const GenomeLoad r = Load("{\n  \"pss\": 0.5,\n  \"prn\": 0.5\n}\n");
  CHECK_FALSE(r.ok);
  const ConfigError* e = FindError(r.errors, "prn");
  REQUIRE(e != nullptr);
  CHECK(e->file == "genome.json");
  CHECK(e->line == 3);
  CHECK(e->column == 3);

  const GenomeLoad text = Load("pss: 0.5\nrsf: 25\n");
  const ConfigError* t = FindError(text.errors, "rsf");
  REQUIRE(t != nullptr);
  CHECK(t->line == 2);
  CHECK(t->column == 1);
}

TEST_CASE("a genome is checked against the bounds it is given", "[proto][genome]") {
  sim::GenomeBounds narrow;
  narrow.upper[0] = 0.3;  // pss
  const GenomeLoad r = Load(R"({"genome": {"pss": 0.4}})", narrow);
  CHECK_FALSE(r.ok);
  const ConfigError* e = FindError(r.errors, "genome.pss");
  REQUIRE(e != nullptr);
  CHECK(e->line == 1);
  CHECK(e->column == 13);
  // The genome's default pss (0.504) is outside too, and says it is a default.
  const GenomeLoad defaults = Load("prn: 0.01\n", narrow);
  const ConfigError* d = FindError(defaults.errors, "pss");
  REQUIRE(d != nullptr);
  CHECK_THAT(d->message, Contains("default"));
}

TEST_CASE("an unknown gene in a JSON genome is an error naming it", "[proto][genome]") {
  const GenomeLoad r = Load("{\"genome\": {\n  \"pss\": 0.5,\n  \"psss\": 0.5\n}}\n");
  CHECK_FALSE(r.ok);
  const ConfigError* e = FindError(r.errors, "genome.psss");
  REQUIRE(e != nullptr);
  CHECK(e->line == 3);
  CHECK(e->column == 3);
}

TEST_CASE("a gene of the wrong type in a JSON genome is an error naming it", "[proto][genome]") {
  const GenomeLoad r = Load("{\n  \"pss\": 0.5,\n  \"rsf\": \"lots\"\n}\n");
  CHECK_FALSE(r.ok);
  const ConfigError* e = FindError(r.errors, "rsf");
  REQUIRE(e != nullptr);
  CHECK(e->line == 3);
}

TEST_CASE("a JSON syntax error is reported at its line", "[proto][genome]") {
  const GenomeLoad r = Load("{\n  \"pss\": 0.5,\n  \"prn\": 0.001,,\n  \"usv\": 0.1\n}\n");
  CHECK_FALSE(r.ok);
  REQUIRE(r.errors.size() == 1);
  CHECK(r.errors[0].line == 3);
  CHECK(r.errors[0].column == 16);
  CHECK(r.errors[0].message.find('\n') == std::string::npos);
}

TEST_CASE("a wrapped genome that is not an object is an error", "[proto][genome]") {
  const GenomeLoad r = Load("{\"fitness\": 1,\n \"genome\": [1, 2]}\n");
  CHECK_FALSE(r.ok);
  const ConfigError* e = FindError(r.errors, "genome");
  REQUIRE(e != nullptr);
  CHECK(e->line == 2);
}

TEST_CASE("an unknown field in a text proto genome is an error naming it", "[proto][genome]") {
  const GenomeLoad r = Load("pss: 0.5\nfoo: 1\n");
  CHECK_FALSE(r.ok);
  REQUIRE(r.errors.size() == 1);
  CHECK(r.errors[0].line == 2);
  CHECK(r.errors[0].field == "foo");
}

TEST_CASE("a genome file on disk loads with the default bounds", "[proto][genome]") {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("forage_proto_genome_file_test_" + std::to_string(::getpid()) + ".json");
  std::ofstream(path) << R"({"genome": {"pss": 0.75}})";
  sim::Genome genome;
  std::vector<ConfigError> errors;
  const bool ok = LoadGenomeFile(path.string(), &genome, &errors);
  std::filesystem::remove(path);
  INFO(FormatErrors(errors));
  CHECK(ok);
  CHECK(genome.pss == 0.75);

  CHECK_FALSE(LoadGenomeFile("/nonexistent/best.json", &genome, &errors));
  CHECK(errors.back().file == "/nonexistent/best.json");
}

}  // namespace
}  // namespace forage::proto
