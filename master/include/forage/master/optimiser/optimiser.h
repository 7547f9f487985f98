// What the master asks of an optimiser (docs/optimisers.md): the genomes of
// the generation in progress (ask), their fitness back (tell), whether to
// stop, and its whole state in and out of the run's checkpoint.
//
// The Evolution (evolution.h) drives any Optimiser the same way, so the run
// store, resume, the common trial seeds, validation, exports and `verify`
// are the optimiser's without it knowing of them. An optimiser draws every
// random number from its own stream, saved in the checkpoint, so the same
// state and the same fitness values always give the same next generation.
#ifndef FORAGE_MASTER_OPTIMISER_OPTIMISER_H_
#define FORAGE_MASTER_OPTIMISER_OPTIMISER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "forage/master/optimiser/ga.h"
#include "forage/proto/wire.pb.h"
#include "forage/sim_core/config.h"

namespace forage::master {

class Optimiser {
 public:
  virtual ~Optimiser() = default;

  // Begins a new run: Ask() then gives generation 0.
  virtual void Start() = 0;
  // Continues after the checkpoint `cp` of the generation just completed
  // (not finished): Ask() then gives the next one. False with *error when the
  // checkpoint is not one this optimiser, with these settings, wrote.
  [[nodiscard]] virtual bool Restore(const pb::Checkpoint& cp, std::string* error) = 0;

  // The genomes of the generation in progress, by individual; at least one.
  virtual const std::vector<sim::Genome>& Ask() const = 0;

  // The fitness of Ask()'s genomes (same order) and their statistics: the
  // optimiser learns from them, decides whether the run stops here, and
  // unless it does, makes the next generation (Ask() gives it afterwards;
  // SaveState() saves it).
  virtual StopReason Tell(const GenerationStats& stats, const std::vector<double>& fitness) = 0;

  // Writes what Restore() needs into the checkpoint of the generation just
  // told: the next generation's genomes, the random stream, and anything of
  // the optimiser's own. Call after Tell(), before the next Ask().
  virtual void SaveState(pb::Checkpoint* cp) const = 0;

  // An estimate of the generations a run takes at most (for progress and
  // ETAs only).
  virtual int GenerationLimit() const = 0;
};

// What the checkpoint of CMA-ES generation `generation` says of it, for the
// reports (status, history.csv, the run report).
struct CmaEsGeneration {
  int evaluations = 0;  // its genomes: the samples and the mean
  double sigma = 0.0;   // the step size it was sampled with
  int restart = 0;      // its start: 0 = the first, then IPOP's restarts
  pb::Genome mean;      // the distribution's mean (individual 0)
};
// False, leaving *out, for a GA generation's checkpoint.
bool ReadCmaEsGeneration(const pb::Checkpoint& cp, int generation, CmaEsGeneration* out);

// The optimiser that `params` names, seeded from the run seed alone.
std::unique_ptr<Optimiser> MakeOptimiser(const GaParams& params, uint64_t run_seed);

}  // namespace forage::master

#endif  // FORAGE_MASTER_OPTIMISER_OPTIMISER_H_
