// forage-worker: serves a forage-master's evaluations over ZeroMQ.
#include "forage/worker/service/worker_service.h"

int main(int argc, char** argv) { return forage::worker::ForageWorkerMain(argc, argv); }
