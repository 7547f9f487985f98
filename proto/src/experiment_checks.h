// The checks of an experiment config that sim::Validate() cannot make.
#ifndef FORAGE_PROTO_EXPERIMENT_CHECKS_H_
#define FORAGE_PROTO_EXPERIMENT_CHECKS_H_

#include <vector>

#include "forage/proto/forage.pb.h"
#include "forage/sim_core/config.h"

namespace forage::proto {

// Checks what is not part of one trial or needs the message itself: trials,
// nest positions given to a CPFA, the GA settings, the GA bounds (finite,
// lower < upper) and the genome within them. Field paths start at the
// top-level message ("trials", "ga.population", "ga.bounds.pss_upper",
// "genome.pss"). Empty = no problem.
std::vector<sim::ConfigProblem> CheckExperiment(const pb::ExperimentConfig& config);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_EXPERIMENT_CHECKS_H_
