// forage-sim: runs, benchmarks and renders trials of one config locally.
#include "forage/worker/cli/sim_commands.h"

int main(int argc, char** argv) { return forage::worker::ForageSimMain(argc, argv); }
