// forage.evaluate() and forage.run(): trials of genomes under a config, on a
// pool of threads with the GIL released, with the seeds and results of
// `forage-sim run` bit for bit.
#ifndef FORAGE_PYTHON_EVALUATION_H_
#define FORAGE_PYTHON_EVALUATION_H_

#include <pybind11/pybind11.h>

namespace forage::python {

// Registers evaluate and run in `m`.
void RegisterEvaluation(pybind11::module_& m);

}  // namespace forage::python

#endif  // FORAGE_PYTHON_EVALUATION_H_
