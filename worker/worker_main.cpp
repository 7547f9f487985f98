// forage-worker: serves a forage-master's evaluations over ZeroMQ.
#include "forage/worker/worker_service.h"

int main(int argc, char** argv) { return forage::worker::ForageWorkerMain(argc, argv); }
