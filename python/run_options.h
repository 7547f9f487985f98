// The keyword arguments evaluate(), run() and record() share: trials, seed(s)
// and threads, checked as forage-sim checks --trials, --seed and --threads.
#ifndef FORAGE_PYTHON_RUN_OPTIONS_H_
#define FORAGE_PYTHON_RUN_OPTIONS_H_

#include <pybind11/pybind11.h>

#include <cstdint>
#include <vector>

#include "python/config_object.h"

namespace forage::python {

// `seed` as a run seed: None gives the config's `seed`; else an int in
// [0, 2^64). Raises ValueError / TypeError otherwise.
uint64_t RunSeed(const Config& config, const pybind11::handle& seed);

// The trial seeds for `seeds` and `trials`: a run seed (None or an int) gives
// forage-sim's seeds of `trials` trials (None: the config's `trials`); a
// sequence of ints is taken as the trial seeds themselves (then `trials` must
// be None or their count).
std::vector<uint64_t> TrialSeeds(const Config& config, const pybind11::handle& seeds,
                                 const pybind11::handle& trials);

// None gives 0 (one thread per core); else an int >= 1.
int ThreadCount(const pybind11::handle& threads);

}  // namespace forage::python

#endif  // FORAGE_PYTHON_RUN_OPTIONS_H_
