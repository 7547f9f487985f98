// The forage-master command line: evolve, resume, status, export (README.md).
#ifndef FORAGE_MASTER_CLI_MASTER_COMMANDS_H_
#define FORAGE_MASTER_CLI_MASTER_COMMANDS_H_

namespace forage::master {

// Runs forage-master with argv; returns the exit code (0 ok, 1 runtime
// failure or interrupted, 2 bad input).
int ForageMasterMain(int argc, char** argv);

}  // namespace forage::master

#endif  // FORAGE_MASTER_CLI_MASTER_COMMANDS_H_
