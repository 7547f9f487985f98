// A genome and the setting it was evolved in, in the forms CPFA-ARGoS reads:
// its loop functions' element (the <CPFA> genome with PrintFinalScore and the
// <settings> of the world: time, targets and their distribution, nests) and a
// complete experiment file that runs headless (`argos3 -c FILE` from the
// CPFA-ARGoS directory). An MPFA setting uses CPFA-ARGoS's multi-nest form:
// the same <CPFA> element plus NestRadius and NestPosition_i in <settings>.
// docs/outputs.md lists every attribute and where its value comes from.
#ifndef FORAGE_PROTO_ARGOS_EXPERIMENT_H_
#define FORAGE_PROTO_ARGOS_EXPERIMENT_H_

#include <cstdint>
#include <string>

#include "forage/sim_core/config.h"
#include "forage/sim_core/genes.h"

namespace forage::proto {

// The foot-bot's distance between its wheels, m: turns in place at `turn_rate`
// rad/s are RobotRotationSpeed = turn_rate * this / 2 wheel speed.
inline constexpr double kFootBotWheelSeparation = 0.14;

// `text` as an XML comment, "<!-- text -->", with every "--" in it (which a
// comment may not hold; a config name may) written "- -".
std::string XmlComment(const std::string& text);

// CPFA-ARGoS's FoodDistribution code of a layout: 0 random, 1 clustered
// (NumberOfClusters squares of ClusterWidthX x ClusterLengthY), 2 power law
// (forage's PARTIALLY_CLUSTERED, the same automatic-rank algorithm).
int ArgosFoodDistribution(sim::TargetDistribution distribution);

// ARGoS's random_seed (a non-zero 32-bit number; 0 would mean "from the
// clock") for a forage seed: the seed itself when it fits, else
// 1 + seed mod (2^32 - 1).
uint32_t ArgosRandomSeed(uint64_t seed);

// <loop_functions library=... label="CPFA_loop_functions"> with the <CPFA>
// genome element and the <settings> of `setting`, each line prefixed by
// `indent`. REQUIRES: sim::Validate(setting) is empty.
std::string CpfaArgosLoopFunctions(const sim::TrialConfig& setting,
                                   const double (&genes)[sim::kGenomeSize],
                                   const std::string& indent);

// A whole CPFA-ARGoS experiment file for `setting`: framework (length,
// ticks per second, `random_seed`), the CPFA controller with the model's
// speeds and tolerances, the loop functions above, the arena with its four
// walls and the robots placed on their start grids around the nests, the
// 2-D dynamics engine, and no visualization. `comment` (one line) goes into
// an XML comment at the top (XmlComment).
std::string CpfaArgosExperiment(const sim::TrialConfig& setting,
                                const double (&genes)[sim::kGenomeSize], uint32_t random_seed,
                                const std::string& comment);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_ARGOS_EXPERIMENT_H_
