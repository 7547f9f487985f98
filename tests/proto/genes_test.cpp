// The gene table (sim_core/genes.json, forage/sim_core/genes.h) against the
// places that cannot be generated from it: forage.proto's Genome and
// GenomeBounds messages, and sim::Genome's members.
#include "forage/sim_core/genes.h"

#include <catch2/catch.hpp>
#include <string>

#include "forage/proto/convert.h"
#include "forage/proto/forage.pb.h"
#include "forage/sim_core/config.h"

namespace forage::proto {
namespace {

using google::protobuf::FieldDescriptor;

TEST_CASE("forage.proto's Genome has the table's genes, in its order, with its defaults",
          "[proto][genes]") {
  const google::protobuf::Descriptor* d = pb::Genome::descriptor();
  REQUIRE(d->field_count() == sim::kGenomeSize);
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    const sim::GeneInfo& gene = sim::kGenes[i];
    INFO("gene " << gene.name);
    const FieldDescriptor* f = d->field(i);
    CHECK(f->name() == gene.name);
    CHECK(f->number() == i + 1);
    REQUIRE(f->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE);
    CHECK(f->default_value_double() == gene.default_value);
  }
}

TEST_CASE("forage.proto's GenomeBounds has each gene's lower and upper bound as its defaults",
          "[proto][genes]") {
  const google::protobuf::Descriptor* d = pb::GenomeBounds::descriptor();
  REQUIRE(d->field_count() == 2 * sim::kGenomeSize);
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    const sim::GeneInfo& gene = sim::kGenes[i];
    INFO("gene " << gene.name);
    const FieldDescriptor* lower = d->field(2 * i);
    const FieldDescriptor* upper = d->field(2 * i + 1);
    CHECK(lower->name() == std::string(gene.name) + "_lower");
    CHECK(upper->name() == std::string(gene.name) + "_upper");
    CHECK(lower->default_value_double() == gene.lower);
    CHECK(upper->default_value_double() == gene.upper);
    CHECK(gene.lower < gene.upper);
    CHECK(gene.default_value >= gene.lower);
    CHECK(gene.default_value <= gene.upper);
  }
}

TEST_CASE("sim::Genome's members, its array order and the proto's fields name the same genes",
          "[proto][genes]") {
  // Each gene set through its own proto accessor to a distinct value must come
  // out in the struct member of the same name and at the table's index.
  pb::Genome g;
  g.set_pss(0.11);
  g.set_prn(0.012);
  g.set_usv(0.33);
  g.set_risd(0.44);
  g.set_rsf(5.5);
  g.set_rlp(6.6);
  g.set_rpd(0.77);
  const sim::Genome genome = ToGenome(g);
  CHECK(genome.pss == 0.11);
  CHECK(genome.prn == 0.012);
  CHECK(genome.usv == 0.33);
  CHECK(genome.risd == 0.44);
  CHECK(genome.rsf == 5.5);
  CHECK(genome.rlp == 6.6);
  CHECK(genome.rpd == 0.77);
  double genes[sim::kGenomeSize];
  sim::GenomeToArray(genome, genes);
  const double expected[] = {0.11, 0.012, 0.33, 0.44, 5.5, 6.6, 0.77};
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    INFO("gene " << sim::kGenes[i].name);
    CHECK(genes[i] == expected[sim::GeneIndex(sim::kGenes[i].name)]);
    CHECK(sim::GeneIndex(sim::kGenes[i].name) == i);
  }
  CHECK(sim::GeneIndex("nonesuch") == -1);
  // The struct's defaults are the table's.
  const sim::Genome defaults;
  sim::GenomeToArray(defaults, genes);
  for (int i = 0; i < sim::kGenomeSize; ++i) CHECK(genes[i] == sim::kGenes[i].default_value);
}

TEST_CASE("every gene has the words and the ARGoS attribute an export needs", "[proto][genes]") {
  for (const sim::GeneInfo& gene : sim::kGenes) {
    INFO("gene " << gene.name);
    CHECK(std::string(gene.label).size() >= 3);
    CHECK(!std::string(gene.title).empty());
    CHECK(!std::string(gene.description).empty());
    CHECK(!std::string(gene.unit).empty());
    const std::string attribute = gene.argos_attribute;
    CHECK((attribute.rfind("ProbabilityOf", 0) == 0 || attribute.rfind("RateOf", 0) == 0 ||
           attribute == "UninformedSearchVariation"));
    CHECK(gene.argos_scale > 0);
    CHECK((std::string(gene.argos_unit).empty() == (gene.argos_scale == 1.0)));
  }
}

}  // namespace
}  // namespace forage::proto
