// The forage-sim command line: `run` and `bench` (see README.md).
#ifndef FORAGE_WORKER_CLI_SIM_COMMANDS_H_
#define FORAGE_WORKER_CLI_SIM_COMMANDS_H_

namespace forage::worker {

// Runs forage-sim with argv; returns the exit code (0 ok, 1 runtime failure,
// 2 bad input). Writes results to stdout and problems to stderr.
int ForageSimMain(int argc, char** argv);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_CLI_SIM_COMMANDS_H_
