// sim::TrialMetrics -> forage.pb.TrialMetrics, for results and reports.
#ifndef FORAGE_WORKER_TRIALS_METRICS_PROTO_H_
#define FORAGE_WORKER_TRIALS_METRICS_PROTO_H_

#include <cstdint>

#include "forage/proto/forage.pb.h"
#include "forage/sim_core/metrics.h"

namespace forage::worker {

void ToProto(const sim::TrialMetrics& metrics, uint64_t seed, pb::TrialMetrics* out);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_TRIALS_METRICS_PROTO_H_
