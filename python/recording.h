// forage.record(): one trial's history as numpy arrays (the trajectory
// recorder of forage/sim_core/trajectory.h, which replays and trajectory
// files use too).
#ifndef FORAGE_PYTHON_RECORDING_H_
#define FORAGE_PYTHON_RECORDING_H_

#include <pybind11/pybind11.h>

namespace forage::python {

// Registers record in `m`.
void RegisterRecording(pybind11::module_& m);

}  // namespace forage::python

#endif  // FORAGE_PYTHON_RECORDING_H_
