// Plain configuration structs for one foraging trial.
//
// Every model constant is a field here, with its default as the member
// initialiser; docs/model.md gives each one's meaning and source. Units are
// metres, seconds and radians unless a name says otherwise. These structs carry
// no protobuf dependency: the proto layer fills them at the edge (see
// proto/config_loader.h) and calls Validate() once; the simulation then assumes
// valid input.
#ifndef FORAGE_SIM_CORE_CONFIG_H_
#define FORAGE_SIM_CORE_CONFIG_H_

#include <cstdint>
#include <string>
#include <vector>

#include "forage/sim_core/genes.h"

namespace forage::sim {

enum class Algorithm : uint8_t {
  kCpfa,  // one central nest
  kMpfa,  // several nests; a robot delivers to the nest closest to its find
};

enum class TargetDistribution : uint8_t {
  kRandom,              // N single targets, uniform
  kClustered,           // N/64 square clusters of 8 x 8 (the last may be partial)
  kPartiallyClustered,  // CPFA-ARGoS's automatic-rank power law (docs/model.md, Targets)
  // iAnt-ARGoS's power law: 4 levels, each of N/256 copies x 4^i clusters of
  // side 2^(3-i) (N a multiple of 256; 1024 = 4 x 8x8, 16 x 4x4, 64 x 2x2, 256 singles).
  kPowerLawCopies,
};

// How the turning angle of an informed search step is drawn.
enum class InformedSearchRule : uint8_t {
  // The paper's rule: heading += N(0, sigma), sigma = w + (2*pi - w) * exp(-lambda * t).
  kSigmaDecay,
  // The paper's own ARGoS code (iAnt-ARGoS): g ~ N(0, w),
  // heading += wrap(g + (2*pi - g) * exp(-lambda * t)).
  kAngleDecay,
  // The paper's own CPFA code: heading += wrap(2*pi * exp(-lambda * t)), no draw.
  kDeterministicDecay,
};

// Which model of the robots' motion and controller a trial runs
// (docs/fidelity.md). Every profile shares the arena, the targets, the nests,
// the pheromones and the nest decision; they differ in how robots move, sense
// each other and time their decisions.
enum class ModelProfile : uint8_t {
  // The reference model of docs/model.md: continuous turn-and-drive, a front
  // sector scan, blocked moves not made. The default; its results are pinned.
  kSpec,
  // CPFA-ARGoS's controller as its sources have it: open-loop motion
  // primitives with dead ticks, a 24-ray proximity-vector detector, bodies
  // that slide along each other, a start that converges on the nest centre,
  // a survey turn after every pickup, searching decisions every half second.
  kCpfaArgos,
  // The paper's own code (iAnt-ARGoS, the paper's branch), its MPFA and its
  // CPFA: continuous wheel control steered every tick, a proximity vector
  // that triggers on anything beside or behind and on close obstacles ahead,
  // arc (MPFA) or pivot (CPFA) avoidance with a straight-run window, a pickup
  // pause, walls the sensor sees, uniform start boxes, edge walks biased as
  // that code's edge rule is.
  kIantArgosMpfa,
  kIantArgosCpfa,
};

// The two profiles of the paper's own code, which share a controller.
inline bool IsIantProfile(ModelProfile p) {
  return p == ModelProfile::kIantArgosMpfa || p == ModelProfile::kIantArgosCpfa;
}

// What a trial's fitness counts (docs/ga.md); TrialMetrics::Fitness reads it.
enum class FitnessCount : uint8_t {
  kDeliveries,  // targets brought to a nest (SPEC, CPFA_ARGOS)
  kPickups,     // targets picked up, as the paper's own code scores a trial
};

// The count's name in prose and reports: "deliveries" or "pickups".
inline const char* FitnessCountNoun(FitnessCount count) {
  return count == FitnessCount::kPickups ? "pickups" : "deliveries";
}

// How robots start (docs/fidelity.md).
enum class StartLayout : uint8_t {
  kGrid,        // a start_spacing grid centred on the home nest (SPEC, CPFA_ARGOS)
  kUniformBox,  // uniform without overlap in a start_box_width x start_box_height box
};

// The seven evolved parameters, in genome order, with their defaults; names,
// units and meanings are in kGenes (genes.h). The members are the one place
// that spells the order out in C++; GenomeToArray() follows it.
struct Genome {
  double pss = kGenes[0].default_value;   // P(switch to searching), per decision
  double prn = kGenes[1].default_value;   // P(return to the nest), per decision
  double usv = kGenes[2].default_value;   // uninformed search variation, rad
  double risd = kGenes[3].default_value;  // informed search decay, per search step
  double rsf = kGenes[4].default_value;   // site fidelity, Poisson rate
  double rlp = kGenes[5].default_value;   // laying pheromone, Poisson rate
  double rpd = kGenes[6].default_value;   // pheromone decay, per second
};
static_assert(GeneIndex("pss") == 0 && GeneIndex("prn") == 1 && GeneIndex("usv") == 2 &&
                  GeneIndex("risd") == 3 && GeneIndex("rsf") == 4 && GeneIndex("rlp") == 5 &&
                  GeneIndex("rpd") == 6,
              "Genome's members must follow the gene table's order (sim_core/genes.json)");

// Genes as an array in genome order, and back.
void GenomeToArray(const Genome& genome, double out[kGenomeSize]);
Genome GenomeFromArray(const double genes[kGenomeSize]);

// Every model constant, grouped as in the table of docs/model.md (Model constants),
// which gives the source of each default.
struct ModelConstants {
  ModelProfile profile = ModelProfile::kSpec;
  // What a trial's fitness counts; the simulator itself ignores it.
  FitnessCount fitness_count = FitnessCount::kDeliveries;

  // World and time.
  double arena_size = 15.0;      // side of the square arena centred on (0,0), m
  double forage_margin = 0.085;  // forage range = +-(arena_size/2 - forage_margin), m
  int ticks_per_second = 16;     // fixed time step = 1 / ticks_per_second

  // Robot.
  double robot_radius = 0.085;      // body radius, m
  double forward_speed = 0.16;      // m/s
  double turn_rate = 1.14;          // turn in place, rad/s
  double heading_tolerance = 0.1;   // turn until the heading error is at most this, rad
  double arrival_tolerance = 0.05;  // a destination this close counts as reached, m

  // Collision avoidance.
  double collision_distance = 0.25;        // centre distance that triggers avoidance, m
  double collision_half_angle = 0.654498;  // front sector half-width, rad (37.5 deg)
  double avoidance_turn_extra = 0.654498;  // turn away by this + |bearing|, rad (37.5 deg)
  double avoidance_forward = 0.08;         // straight run after the turn, m

  // Controller.
  double decision_interval = 0.5;    // PSS / PRN tests, s
  double scan_interval = 0.5;        // target scan while searching, s
  double start_spacing = 0.2;        // start grid spacing around the nest, m
  double search_step = 0.08;         // correlated random walk step, m
  double detection_radius = 0.13;    // pick up a target whose centre is this close, m
  double density_radius = 0.283;     // k counts targets this close to the robot, m
  bool pickup_first_placed = false;  // pick up the first-placed target in range, not the nearest
                                     // (the ARGoS-derived profiles set it)
  InformedSearchRule informed_search_rule = InformedSearchRule::kSigmaDecay;

  // Pheromones.
  double pheromone_threshold = 0.001;  // a waypoint is removed at or below this strength

  // Nests.
  double cpfa_nest_radius = 0.5;   // m
  double mpfa_nest_radius = 0.25;  // m

  // Targets.
  double target_radius = 0.05;          // m
  int placement_tries = 200;            // tries per cluster before the layout is redrawn
  int layout_attempts = 100;            // redraws before target placement is an error
  double cluster_spacing_factor = 3.0;  // cluster grid spacing, in target radii (>= 2)
  int cluster_side = 8;                 // CLUSTERED: clusters of side x side targets

  // Every profile but SPEC (docs/fidelity.md); SPEC ignores these.
  double proximity_range = 0.1;    // each ray reaches this far beyond the body, m
  int proximity_rays = 24;         // evenly spaced, the first half a spacing left of ahead
  double wheel_track = 0.14;       // distance between the wheels, m
  double turn_wheel_speed = 0.08;  // wheel speed of a turn in place, m/s
  double contact_slide = 1.0;      // share of a blocked move's sideways part still made
  double contact_push = 1.0;       // share of its part into the other body that pushes that
                                   // body along (calibrated, docs/fidelity.md)
  int contact_depth = 1;           // bodies one push moves in a row: a pushed body blocked
                                   // by another pushes that one in turn, up to this many
  bool walls = false;              // walls on the arena border that the rays see
  double wall_inset = 0.05;        // a wall's inner face lies this far inside the border, m
  StartLayout start_layout = StartLayout::kGrid;
  double start_box_width = 1.0;   // x extent of a nest's start box, m
  double start_box_height = 2.0;  // y extent, m

  // Profile CPFA_ARGOS only.
  double turn_arc_per_degree = 0.00105;  // turn-time guess: m of wheel arc per degree to turn
  double turn_efficiency = 0.88;         // share of the wheels' nominal yaw rate a turn achieves
                                         // (calibrated, docs/fidelity.md)
  double pheromone_stamp = 0.0;    // laying times round down to a multiple of this, s (0 = exact)
  double pheromone_refresh = 0.0;  // pheromone weights decay and expire only this often, s
                                   // (0 = strengths follow the clock continuously)

  // Profiles IANT_ARGOS_* only.
  double proximity_clear_length = 0.05;  // a proximity vector ahead this long or longer collides
  double avoid_outer_wheel = 0.133;      // avoidance arc: the wheel away from the obstacle, m/s
  double avoid_inner_wheel = 0.0665;     // and the wheel on its side, m/s (0 = pivot)
  double straight_run_min = 0.0;         // after avoiding, drive straight at least this long, s
  double straight_run_max = 1.0;         // and at most this long (uniform), s
  double pickup_pause = 4.0;             // the wheel command persists this long after a pickup, s
  double pheromone_clock = 5.0;          // pheromone time unit, s (rpd is per unit)
};

struct Point {
  double x = 0.0;
  double y = 0.0;
};

// One experiment setting: what is simulated in each trial.
struct TrialConfig {
  Algorithm algorithm = Algorithm::kMpfa;
  int robots = 16;
  int targets = 256;
  TargetDistribution distribution = TargetDistribution::kPartiallyClustered;
  double length_seconds = 600.0;  // experiment length, s
  int nests = 4;                  // MPFA only; CPFA always has one nest at (0,0)
  // Optional explicit nest centres (MPFA); empty = the grid rule (docs/model.md, Nests).
  std::vector<Point> nest_positions;
  ModelConstants model;
};

// One problem found by Validate(): the dotted field path ("robots",
// "model.robot_radius", "nest_positions[2]") and what is wrong with it.
struct ConfigProblem {
  std::string field;
  std::string message;
};

// The limits that bound a trial's memory and time: cells of any one of its
// spatial grids (the arena over a grid's cell size, squared), simulation
// ticks, and robot-ticks.
inline constexpr int64_t kMaxGridCells = int64_t{1} << 24;
inline constexpr int64_t kMaxTicks = 100000000;
inline constexpr double kMaxRobotTicks = 1e11;
// The most proximity rays a robot may have (model.proximity_rays).
inline constexpr int kMaxProximityRays = 360;
// The longest chain of bodies one push may move (model.contact_depth).
inline constexpr int kMaxContactDepth = 8;

// Cell sizes of the trial's grids, m: the target field's (detection and
// density scans), the robot grid's (neighbour scans) and the target
// placement index's (the 2r spacing test).
double TargetFieldCell(const ModelConstants& m);
double RobotGridCell(const ModelConstants& m);
double PlacementCell(const ModelConstants& m);

// Checks every impossible value (non-positive lengths, robots <= 0, a nest
// outside the arena, more targets than can be placed, a trial too large for
// the limits above, ...). Returns all problems found; empty = valid.
std::vector<ConfigProblem> Validate(const TrialConfig& config);

// Lower and upper bounds of each gene, in genome order (the table's by
// default), used to validate genomes and by the GA.
struct GenomeBounds {
  double lower[kGenomeSize] = {kGenes[0].lower, kGenes[1].lower, kGenes[2].lower, kGenes[3].lower,
                               kGenes[4].lower, kGenes[5].lower, kGenes[6].lower};
  double upper[kGenomeSize] = {kGenes[0].upper, kGenes[1].upper, kGenes[2].upper, kGenes[3].upper,
                               kGenes[4].upper, kGenes[5].upper, kGenes[6].upper};
};

// Field names of the genes in genome order: "pss", "prn", ..., "rpd" (kGenes).
extern const char* const kGeneNames[kGenomeSize];

// Checks a genome against bounds (and for NaN). Field paths are gene names.
std::vector<ConfigProblem> Validate(const Genome& genome, const GenomeBounds& bounds);

// Nest centres for a config: (0,0) for CPFA; the explicit list or the grid rule
// for MPFA (n nests on a ceil(sqrt(n)) x ceil(n/cols) grid, each at the centre
// of its cell: 4 nests -> (+-W/4, +-W/4)).
std::vector<Point> NestCentres(const TrialConfig& config);

// Nest radius for the config's algorithm, m.
double NestRadius(const TrialConfig& config);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_CONFIG_H_
