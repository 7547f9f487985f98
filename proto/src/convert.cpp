// Field-by-field copies between forage.proto messages and sim_core structs.
// Genes are copied by name, through reflection, in the order of the gene
// table (forage/sim_core/genes.h), so the proto's field numbers and order do
// not matter; tests/proto/genes_test.cpp checks that every name exists.
#include "forage/proto/convert.h"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "forage/proto/profile_defaults.h"

namespace forage::proto {

namespace {

// The double field `<gene name><suffix>` of `message`. A missing field is a
// programming error that tests catch; it aborts with the name rather than
// dereference null.
const google::protobuf::FieldDescriptor* GeneField(const google::protobuf::Descriptor* message,
                                                   int gene, const char* suffix) {
  const std::string name = std::string(sim::kGenes[gene].name) + suffix;
  const google::protobuf::FieldDescriptor* field = message->FindFieldByName(name);
  if (field == nullptr || field->cpp_type() != google::protobuf::FieldDescriptor::CPPTYPE_DOUBLE) {
    std::fprintf(stderr, "forage: %s has no double field '%s'\n", message->full_name().c_str(),
                 name.c_str());
    std::abort();
  }
  return field;
}

sim::Algorithm ToAlgorithm(pb::Algorithm algorithm) {
  switch (algorithm) {
    case pb::CPFA:
      return sim::Algorithm::kCpfa;
    case pb::MPFA:
      return sim::Algorithm::kMpfa;
  }
  return sim::Algorithm::kMpfa;  // unreachable: the parser accepts declared values only
}

sim::TargetDistribution ToDistribution(pb::TargetDistribution distribution) {
  switch (distribution) {
    case pb::RANDOM:
      return sim::TargetDistribution::kRandom;
    case pb::CLUSTERED:
      return sim::TargetDistribution::kClustered;
    case pb::PARTIALLY_CLUSTERED:
      return sim::TargetDistribution::kPartiallyClustered;
    case pb::POWER_LAW_COPIES:
      return sim::TargetDistribution::kPowerLawCopies;
  }
  return sim::TargetDistribution::kPartiallyClustered;  // unreachable, as above
}

sim::InformedSearchRule ToSearchRule(pb::InformedSearchRule rule) {
  switch (rule) {
    case pb::SIGMA_DECAY:
      return sim::InformedSearchRule::kSigmaDecay;
    case pb::ANGLE_DECAY:
      return sim::InformedSearchRule::kAngleDecay;
    case pb::DETERMINISTIC_DECAY:
      return sim::InformedSearchRule::kDeterministicDecay;
  }
  return sim::InformedSearchRule::kSigmaDecay;  // unreachable, as above
}

sim::ModelProfile ToProfile(pb::ModelProfile p) {
  switch (p) {
    case pb::SPEC:
      return sim::ModelProfile::kSpec;
    case pb::CPFA_ARGOS:
      return sim::ModelProfile::kCpfaArgos;
    case pb::IANT_ARGOS_MPFA:
      return sim::ModelProfile::kIantArgosMpfa;
    case pb::IANT_ARGOS_CPFA:
      return sim::ModelProfile::kIantArgosCpfa;
  }
  return sim::ModelProfile::kSpec;  // unreachable: the parser accepts only known values
}

}  // namespace

sim::FitnessCount ToFitnessCount(pb::FitnessCount count) {
  return count == pb::PICKUPS ? sim::FitnessCount::kPickups : sim::FitnessCount::kDeliveries;
}

pb::FitnessCount FromFitnessCount(sim::FitnessCount count) {
  return count == sim::FitnessCount::kPickups ? pb::PICKUPS : pb::DELIVERIES;
}

sim::ModelConstants ToModelConstants(const pb::ModelConstants& model) {
  pb::ModelConstants m = model;
  ApplyProfileDefaults(&m);
  sim::ModelConstants c;
  c.arena_size = m.arena_size();
  c.forage_margin = m.forage_margin();
  c.ticks_per_second = m.ticks_per_second();
  c.robot_radius = m.robot_radius();
  c.forward_speed = m.forward_speed();
  c.turn_rate = m.turn_rate();
  c.heading_tolerance = m.heading_tolerance();
  c.arrival_tolerance = m.arrival_tolerance();
  c.collision_distance = m.collision_distance();
  c.collision_half_angle = m.collision_half_angle();
  c.avoidance_turn_extra = m.avoidance_turn_extra();
  c.avoidance_forward = m.avoidance_forward();
  c.decision_interval = m.decision_interval();
  c.scan_interval = m.scan_interval();
  c.start_spacing = m.start_spacing();
  c.search_step = m.search_step();
  c.detection_radius = m.detection_radius();
  c.density_radius = m.density_radius();
  c.informed_search_rule = ToSearchRule(m.informed_search_rule());
  c.pheromone_threshold = m.pheromone_threshold();
  c.cpfa_nest_radius = m.cpfa_nest_radius();
  c.mpfa_nest_radius = m.mpfa_nest_radius();
  c.target_radius = m.target_radius();
  c.placement_tries = m.placement_tries();
  c.cluster_spacing_factor = m.cluster_spacing_factor();
  c.cluster_side = m.cluster_side();
  c.layout_attempts = m.layout_attempts();
  c.profile = ToProfile(m.profile());
  c.fitness_count = ToFitnessCount(m.fitness_count());
  c.proximity_range = m.proximity_range();
  c.proximity_rays = m.proximity_rays();
  c.wheel_track = m.wheel_track();
  c.turn_wheel_speed = m.turn_wheel_speed();
  c.turn_arc_per_degree = m.turn_arc_per_degree();
  c.turn_efficiency = m.turn_efficiency();
  c.pheromone_stamp = m.pheromone_stamp();
  c.pheromone_refresh = m.pheromone_refresh();
  c.pickup_first_placed = m.pickup_first_placed();
  c.contact_slide = m.contact_slide();
  c.contact_push = m.contact_push();
  c.contact_depth = m.contact_depth();
  c.proximity_clear_length = m.proximity_clear_length();
  c.avoid_outer_wheel = m.avoid_outer_wheel();
  c.avoid_inner_wheel = m.avoid_inner_wheel();
  c.straight_run_min = m.straight_run_min();
  c.straight_run_max = m.straight_run_max();
  c.pickup_pause = m.pickup_pause();
  c.pheromone_clock = m.pheromone_clock();
  c.walls = m.walls();
  c.wall_inset = m.wall_inset();
  c.start_layout =
      m.start_layout() == pb::GRID ? sim::StartLayout::kGrid : sim::StartLayout::kUniformBox;
  c.start_box_width = m.start_box_width();
  c.start_box_height = m.start_box_height();
  return c;
}

sim::TrialConfig ToTrialConfig(const pb::ExperimentConfig& config) {
  sim::TrialConfig t;
  t.algorithm = ToAlgorithm(config.algorithm());
  t.robots = config.robots();
  t.targets = config.targets();
  t.distribution = ToDistribution(config.distribution());
  t.length_seconds = config.length_seconds();
  t.nests = config.nests();
  t.nest_positions.reserve(static_cast<size_t>(config.nest_positions_size()));
  for (const pb::Point& p : config.nest_positions()) t.nest_positions.push_back({p.x(), p.y()});
  // Listing the positions is enough; writing `nests` as well is allowed, and
  // sim::Validate reports it if the two disagree.
  if (!config.has_nests() && config.nest_positions_size() > 0) {
    t.nests = config.nest_positions_size();
  }
  t.model = ToModelConstants(config.model());
  return t;
}

void GenomeToGenes(const pb::Genome& g, double out[sim::kGenomeSize]) {
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    out[i] = g.GetReflection()->GetDouble(g, GeneField(pb::Genome::descriptor(), i, ""));
  }
}

sim::Genome ToGenome(const pb::Genome& g) {
  double genes[sim::kGenomeSize];
  GenomeToGenes(g, genes);
  return sim::GenomeFromArray(genes);
}

pb::Genome FromGenome(const sim::Genome& genome) {
  double genes[sim::kGenomeSize];
  sim::GenomeToArray(genome, genes);
  pb::Genome g;
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    g.GetReflection()->SetDouble(&g, GeneField(pb::Genome::descriptor(), i, ""), genes[i]);
  }
  return g;
}

sim::GenomeBounds ToBounds(const pb::GenomeBounds& b) {
  sim::GenomeBounds bounds;
  const google::protobuf::Descriptor* d = pb::GenomeBounds::descriptor();
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    bounds.lower[i] = b.GetReflection()->GetDouble(b, GeneField(d, i, "_lower"));
    bounds.upper[i] = b.GetReflection()->GetDouble(b, GeneField(d, i, "_upper"));
  }
  return bounds;
}

pb::GenomeBounds FromBounds(const sim::GenomeBounds& bounds) {
  pb::GenomeBounds b;
  const google::protobuf::Descriptor* d = pb::GenomeBounds::descriptor();
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    b.GetReflection()->SetDouble(&b, GeneField(d, i, "_lower"), bounds.lower[i]);
    b.GetReflection()->SetDouble(&b, GeneField(d, i, "_upper"), bounds.upper[i]);
  }
  return b;
}

}  // namespace forage::proto
