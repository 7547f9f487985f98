// Conversions between the protobuf config messages (forage.proto) and the plain
// sim_core structs (forage/sim_core/config.h).
//
// A field absent from a message converts to its proto default, which equals
// the struct's default, so converting an empty message gives the struct's
// default value. Conversions copy values only: they do not validate (see
// config_loader.h for loading with validation).
#ifndef FORAGE_PROTO_CONVERT_H_
#define FORAGE_PROTO_CONVERT_H_

#include "forage/proto/forage.pb.h"
#include "forage/sim_core/config.h"

namespace forage::proto {

sim::ModelConstants ToModelConstants(const pb::ModelConstants& model);

// model.fitness_count, both ways.
sim::FitnessCount ToFitnessCount(pb::FitnessCount count);
pb::FitnessCount FromFitnessCount(sim::FitnessCount count);

// The trial settings of an experiment. `nests`, when absent from the message
// while nest_positions is given, is the number of positions. The fields that
// are not about one trial (name, trials, seed, genome, ga) are not copied.
sim::TrialConfig ToTrialConfig(const pb::ExperimentConfig& config);

sim::Genome ToGenome(const pb::Genome& genome);
// The genes of `genome` in the gene table's order (forage/sim_core/genes.h).
void GenomeToGenes(const pb::Genome& genome, double out[sim::kGenomeSize]);
// Sets all seven genes, so the message round-trips exactly through ToGenome.
pb::Genome FromGenome(const sim::Genome& genome);

sim::GenomeBounds ToBounds(const pb::GenomeBounds& bounds);
// Sets all fourteen bounds.
pb::GenomeBounds FromBounds(const sim::GenomeBounds& bounds);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_CONVERT_H_
