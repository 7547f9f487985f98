// The proto defaults are the sim_core struct defaults (those of docs/model.md
// and docs/ga.md), and the conversions copy every field.
#include <catch2/catch.hpp>

#include "forage/proto/convert.h"
#include "forage/proto/profile_defaults.h"

namespace forage::proto {
namespace {

TEST_CASE("an empty ModelConstants message converts to the struct's defaults",
          "[proto][defaults]") {
  const sim::ModelConstants want;
  const sim::ModelConstants got = ToModelConstants(pb::ModelConstants());
  CHECK(got.arena_size == want.arena_size);
  CHECK(got.forage_margin == want.forage_margin);
  CHECK(got.ticks_per_second == want.ticks_per_second);
  CHECK(got.robot_radius == want.robot_radius);
  CHECK(got.forward_speed == want.forward_speed);
  CHECK(got.turn_rate == want.turn_rate);
  CHECK(got.heading_tolerance == want.heading_tolerance);
  CHECK(got.arrival_tolerance == want.arrival_tolerance);
  CHECK(got.collision_distance == want.collision_distance);
  CHECK(got.collision_half_angle == want.collision_half_angle);
  CHECK(got.avoidance_turn_extra == want.avoidance_turn_extra);
  CHECK(got.avoidance_forward == want.avoidance_forward);
  CHECK(got.decision_interval == want.decision_interval);
  CHECK(got.scan_interval == want.scan_interval);
  CHECK(got.start_spacing == want.start_spacing);
  CHECK(got.search_step == want.search_step);
  CHECK(got.detection_radius == want.detection_radius);
  CHECK(got.density_radius == want.density_radius);
  CHECK(got.informed_search_rule == want.informed_search_rule);
  CHECK(got.pheromone_threshold == want.pheromone_threshold);
  CHECK(got.cpfa_nest_radius == want.cpfa_nest_radius);
  CHECK(got.profile == want.profile);
  CHECK(got.fitness_count == want.fitness_count);
  CHECK(got.proximity_range == want.proximity_range);
  CHECK(got.proximity_rays == want.proximity_rays);
  CHECK(got.wheel_track == want.wheel_track);
  CHECK(got.turn_wheel_speed == want.turn_wheel_speed);
  CHECK(got.turn_arc_per_degree == want.turn_arc_per_degree);
  CHECK(got.turn_efficiency == want.turn_efficiency);
  CHECK(got.pheromone_stamp == want.pheromone_stamp);
  CHECK(got.pheromone_refresh == want.pheromone_refresh);
  CHECK(got.pickup_first_placed == want.pickup_first_placed);
  CHECK(got.contact_slide == want.contact_slide);
  CHECK(got.contact_push == want.contact_push);
  CHECK(got.contact_depth == want.contact_depth);
  CHECK(got.proximity_clear_length == want.proximity_clear_length);
  CHECK(got.avoid_outer_wheel == want.avoid_outer_wheel);
  CHECK(got.avoid_inner_wheel == want.avoid_inner_wheel);
  CHECK(got.straight_run_min == want.straight_run_min);
  CHECK(got.straight_run_max == want.straight_run_max);
  CHECK(got.pickup_pause == want.pickup_pause);
  CHECK(got.pheromone_clock == want.pheromone_clock);
  CHECK(got.walls == want.walls);
  CHECK(got.wall_inset == want.wall_inset);
  CHECK(got.start_layout == want.start_layout);
  CHECK(got.start_box_width == want.start_box_width);
  CHECK(got.start_box_height == want.start_box_height);
  CHECK(got.mpfa_nest_radius == want.mpfa_nest_radius);
  CHECK(got.target_radius == want.target_radius);
  CHECK(got.placement_tries == want.placement_tries);
  CHECK(got.cluster_spacing_factor == want.cluster_spacing_factor);
  CHECK(got.cluster_side == want.cluster_side);
  CHECK(got.layout_attempts == want.layout_attempts);
  // A field added to the message must be added to the checks above (and to
  // ToModelConstants).
  CHECK(pb::ModelConstants::descriptor()->field_count() == 53);
}

TEST_CASE("an empty ExperimentConfig converts to the default TrialConfig", "[proto][defaults]") {
  const sim::TrialConfig want;
  const sim::TrialConfig got = ToTrialConfig(pb::ExperimentConfig());
  CHECK(got.algorithm == want.algorithm);
  CHECK(got.robots == want.robots);
  CHECK(got.targets == want.targets);
  CHECK(got.distribution == want.distribution);
  CHECK(got.length_seconds == want.length_seconds);
  CHECK(got.nests == want.nests);
  CHECK(got.nest_positions.empty());
  CHECK(pb::ExperimentConfig().trials() == 8);
  CHECK(pb::ExperimentConfig().seed() == 1);
}

TEST_CASE("the default Genome message is the default sim genome", "[proto][defaults]") {
  const sim::Genome want;
  const sim::Genome got = ToGenome(pb::Genome());
  CHECK(got.pss == want.pss);
  CHECK(got.prn == want.prn);
  CHECK(got.usv == want.usv);
  CHECK(got.risd == want.risd);
  CHECK(got.rsf == want.rsf);
  CHECK(got.rlp == want.rlp);
  CHECK(got.rpd == want.rpd);
  CHECK(pb::Genome::descriptor()->field_count() == sim::kGenomeSize);
}

TEST_CASE("the default GenomeBounds message has the default gene bounds", "[proto][defaults]") {
  const sim::GenomeBounds want;
  const sim::GenomeBounds got = ToBounds(pb::GenomeBounds());
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    INFO("gene " << sim::kGeneNames[i]);
    CHECK(got.lower[i] == want.lower[i]);
    CHECK(got.upper[i] == want.upper[i]);
  }
  CHECK(pb::GenomeBounds::descriptor()->field_count() == 2 * sim::kGenomeSize);
}

TEST_CASE("the bounds fields are named after the genes", "[proto][defaults]") {
  // experiment_checks.cpp finds them by these names.
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    const std::string gene = sim::kGeneNames[i];
    CHECK(pb::GenomeBounds::descriptor()->FindFieldByName(gene + "_lower") != nullptr);
    CHECK(pb::GenomeBounds::descriptor()->FindFieldByName(gene + "_upper") != nullptr);
    CHECK(pb::Genome::descriptor()->FindFieldByName(gene) != nullptr);
  }
}

TEST_CASE("the default GA settings are the paper's (docs/ga.md)", "[proto][defaults]") {
  const pb::GaSettings ga;
  CHECK(ga.population() == 50);
  CHECK(ga.generations() == 100);
  CHECK(ga.trials() == 8);
  CHECK(ga.crossover_swap_probability() == 0.5);
  CHECK(ga.mutation_probability() == 0.05);
  CHECK(ga.mutation_sd_fraction() == 0.02);
  CHECK(ga.elites() == 1);
  CHECK(ga.diversity_threshold() == 0.04);
  CHECK(ga.convergence_ratio() == 0.95);
  CHECK(ga.tournament_size() == 2);
  CHECK(ga.init_risd_rate() == 5);
  CHECK(ga.init_rpd_rate() == 10);
  CHECK(ga.validation_trials() == 32);
  CHECK(ga.validation_candidates() == 5);
}

TEST_CASE("a genome round-trips exactly through FromGenome and ToGenome", "[proto][convert]") {
  const sim::Genome genome{0.1, 0.0123456789012345, 1.23456789, 0.7, 19.5, 0.25, 0.999};
  const sim::Genome back = ToGenome(FromGenome(genome));
  CHECK(back.pss == genome.pss);
  CHECK(back.prn == genome.prn);
  CHECK(back.usv == genome.usv);
  CHECK(back.risd == genome.risd);
  CHECK(back.rsf == genome.rsf);
  CHECK(back.rlp == genome.rlp);
  CHECK(back.rpd == genome.rpd);
}

TEST_CASE("bounds round-trip exactly through FromBounds and ToBounds", "[proto][convert]") {
  sim::GenomeBounds bounds;
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    bounds.lower[i] = 0.1 * i;
    bounds.upper[i] = 1.0 + i;
  }
  const sim::GenomeBounds back = ToBounds(FromBounds(bounds));
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    CHECK(back.lower[i] == bounds.lower[i]);
    CHECK(back.upper[i] == bounds.upper[i]);
  }
}

TEST_CASE("listing nest positions without nests sets the nest count", "[proto][convert]") {
  pb::ExperimentConfig config;
  for (int i = 0; i < 3; ++i) {
    pb::Point* p = config.add_nest_positions();
    p->set_x(i);
    p->set_y(-i);
  }
  sim::TrialConfig trial = ToTrialConfig(config);
  CHECK(trial.nests == 3);
  REQUIRE(trial.nest_positions.size() == 3);
  CHECK(trial.nest_positions[2].x == 2.0);
  CHECK(trial.nest_positions[2].y == -2.0);

  config.set_nests(5);  // written explicitly: kept, for sim::Validate to compare
  trial = ToTrialConfig(config);
  CHECK(trial.nests == 5);
}

TEST_CASE("the enums convert value by value", "[proto][convert]") {
  pb::ExperimentConfig config;
  config.set_algorithm(pb::CPFA);
  config.set_distribution(pb::CLUSTERED);
  config.mutable_model()->set_informed_search_rule(pb::ANGLE_DECAY);
  sim::TrialConfig trial = ToTrialConfig(config);
  CHECK(trial.algorithm == sim::Algorithm::kCpfa);
  CHECK(trial.distribution == sim::TargetDistribution::kClustered);
  CHECK(trial.model.informed_search_rule == sim::InformedSearchRule::kAngleDecay);

  config.set_algorithm(pb::MPFA);
  config.set_distribution(pb::RANDOM);
  config.mutable_model()->set_informed_search_rule(pb::SIGMA_DECAY);
  trial = ToTrialConfig(config);
  CHECK(trial.algorithm == sim::Algorithm::kMpfa);
  CHECK(trial.distribution == sim::TargetDistribution::kRandom);
  CHECK(trial.model.informed_search_rule == sim::InformedSearchRule::kSigmaDecay);

  config.set_distribution(pb::PARTIALLY_CLUSTERED);
  CHECK(ToTrialConfig(config).distribution == sim::TargetDistribution::kPartiallyClustered);
}

TEST_CASE("a profile fills the constants it defines and the config leaves unset",
          "[proto][profile]") {
  pb::ModelConstants m;
  m.set_profile(pb::IANT_ARGOS_MPFA);
  m.set_search_step(0.2);  // set in the config: kept
  ApplyProfileDefaults(&m);
  CHECK(m.search_step() == 0.2);
  CHECK(m.has_detection_radius());
  CHECK(m.detection_radius() == 0.06);
  CHECK(m.walls());
  CHECK(m.decision_interval() == 5.0);
  pb::ModelConstants cpfa;
  cpfa.set_profile(pb::IANT_ARGOS_CPFA);
  ApplyProfileDefaults(&cpfa);
  CHECK(cpfa.avoid_inner_wheel() == 0.0);
  CHECK(cpfa.informed_search_rule() == pb::DETERMINISTIC_DECAY);
  CHECK(ToModelConstants(cpfa).pheromone_clock == 1.0);
  // The paper's own code scores a trial by its pickups, CPFA-ARGoS by its deliveries.
  CHECK(ToModelConstants(m).fitness_count == sim::FitnessCount::kPickups);
  CHECK(ToModelConstants(cpfa).fitness_count == sim::FitnessCount::kPickups);
  pb::ModelConstants delivered = cpfa;
  delivered.set_fitness_count(pb::DELIVERIES);  // set in the config: kept
  CHECK(ToModelConstants(delivered).fitness_count == sim::FitnessCount::kDeliveries);
  pb::ModelConstants argos;
  argos.set_profile(pb::CPFA_ARGOS);
  CHECK(ToModelConstants(argos).cpfa_nest_radius == 0.25);
  CHECK(ToModelConstants(argos).fitness_count == sim::FitnessCount::kDeliveries);
  // SPEC defines nothing: the message is left as it was.
  pb::ModelConstants spec;
  ApplyProfileDefaults(&spec);
  CHECK(spec.ByteSizeLong() == 0);
  // Every profile's table parses (ApplyProfileDefaults throws on a broken one).
  for (int p = pb::ModelProfile_MIN; p <= pb::ModelProfile_MAX; ++p) {
    pb::ModelConstants any;
    any.set_profile(static_cast<pb::ModelProfile>(p));
    CHECK_NOTHROW(ApplyProfileDefaults(&any));
  }
}

}  // namespace
}  // namespace forage::proto
