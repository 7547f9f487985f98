// Field-by-field copies between forage.proto messages and sim_core structs.
#include "forage/proto/convert.h"

namespace forage::proto {

namespace {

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
  }
  return sim::TargetDistribution::kPartiallyClustered;  // unreachable, as above
}

sim::InformedSearchRule ToSearchRule(pb::InformedSearchRule rule) {
  switch (rule) {
    case pb::SIGMA_DECAY:
      return sim::InformedSearchRule::kSigmaDecay;
    case pb::ANGLE_DECAY:
      return sim::InformedSearchRule::kAngleDecay;
  }
  return sim::InformedSearchRule::kSigmaDecay;  // unreachable, as above
}

}  // namespace

sim::ModelConstants ToModelConstants(const pb::ModelConstants& m) {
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

sim::Genome ToGenome(const pb::Genome& g) {
  sim::Genome genome;
  genome.pss = g.pss();
  genome.prn = g.prn();
  genome.usv = g.usv();
  genome.risd = g.risd();
  genome.rsf = g.rsf();
  genome.rlp = g.rlp();
  genome.rpd = g.rpd();
  return genome;
}

pb::Genome FromGenome(const sim::Genome& genome) {
  pb::Genome g;
  g.set_pss(genome.pss);
  g.set_prn(genome.prn);
  g.set_usv(genome.usv);
  g.set_risd(genome.risd);
  g.set_rsf(genome.rsf);
  g.set_rlp(genome.rlp);
  g.set_rpd(genome.rpd);
  return g;
}

sim::GenomeBounds ToBounds(const pb::GenomeBounds& b) {
  sim::GenomeBounds bounds;
  const double lower[sim::kGenomeSize] = {b.pss_lower(),  b.prn_lower(), b.usv_lower(),
                                          b.risd_lower(), b.rsf_lower(), b.rlp_lower(),
                                          b.rpd_lower()};
  const double upper[sim::kGenomeSize] = {b.pss_upper(),  b.prn_upper(), b.usv_upper(),
                                          b.risd_upper(), b.rsf_upper(), b.rlp_upper(),
                                          b.rpd_upper()};
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    bounds.lower[i] = lower[i];
    bounds.upper[i] = upper[i];
  }
  return bounds;
}

pb::GenomeBounds FromBounds(const sim::GenomeBounds& bounds) {
  pb::GenomeBounds b;
  b.set_pss_lower(bounds.lower[0]);
  b.set_pss_upper(bounds.upper[0]);
  b.set_prn_lower(bounds.lower[1]);
  b.set_prn_upper(bounds.upper[1]);
  b.set_usv_lower(bounds.lower[2]);
  b.set_usv_upper(bounds.upper[2]);
  b.set_risd_lower(bounds.lower[3]);
  b.set_risd_upper(bounds.upper[3]);
  b.set_rsf_lower(bounds.lower[4]);
  b.set_rsf_upper(bounds.upper[4]);
  b.set_rlp_lower(bounds.lower[5]);
  b.set_rlp_upper(bounds.upper[5]);
  b.set_rpd_lower(bounds.lower[6]);
  b.set_rpd_upper(bounds.upper[6]);
  return b;
}

}  // namespace forage::proto
