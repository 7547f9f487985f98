// forage-master: evolves CPFA / MPFA genomes over worker processes.
#include "forage/master/cli/master_commands.h"

int main(int argc, char** argv) { return forage::master::ForageMasterMain(argc, argv); }
