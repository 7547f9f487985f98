// How the task book names tasks and genomes in its messages, and the bytes
// it compares results by. Private to master/src/dispatch.
#ifndef FORAGE_MASTER_DISPATCH_TASK_TEXT_H_
#define FORAGE_MASTER_DISPATCH_TASK_TEXT_H_

#include <cstdio>
#include <string>

#include "forage/master/dispatch/evaluator.h"
#include "forage/proto/convert.h"
#include "forage/proto/wire.pb.h"
#include "forage/sim_core/genes.h"

namespace forage::master {

// "pss=0.5 prn=0.001 ...": every gene, exactly.
inline std::string GenomeText(const pb::Genome& g) {
  double genes[sim::kGenomeSize];
  proto::GenomeToGenes(g, genes);
  std::string text;
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s=%.17g", i == 0 ? "" : " ", sim::kGenes[i].name, genes[i]);
    text += buf;
  }
  return text;
}

// "generation G, individual I" or "validation candidate I".
inline std::string TaskName(const EvalTask& t) {
  if (t.generation == kValidationTaskGeneration) {
    return "validation candidate " + std::to_string(t.individual);
  }
  return "generation " + std::to_string(t.generation) + ", individual " +
         std::to_string(t.individual);
}

// A result's trials as the bytes a stored evaluation keeps.
inline std::string TrialBytes(const pb::Result& r) {
  pb::TrialMetricsList list;
  *list.mutable_trials() = r.trials();
  return list.SerializeAsString();
}

}  // namespace forage::master

#endif  // FORAGE_MASTER_DISPATCH_TASK_TEXT_H_
