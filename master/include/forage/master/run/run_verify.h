// Checks a whole run store: every row against its digest, and every stored
// number against what it was computed from (a fitness from its trials, a
// trial's seed from the run seed, a generation's statistics and checkpoint
// from its evaluations, the best so far from the generations before it).
// `forage-master verify` prints the report; `resume` and `export` refuse a
// store that fails it.
#ifndef FORAGE_MASTER_STORE_RUN_VERIFY_H_
#define FORAGE_MASTER_STORE_RUN_VERIFY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "forage/master/store/run_store.h"
#include "forage/proto/forage.pb.h"

namespace forage::master {

struct VerifyReport {
  int64_t evaluations = 0;  // rows checked
  int generations = 0;
  int validations = 0;                // rows of the validation step
  bool has_digests = true;            // false: a version 1 store (no digests to check)
  std::vector<std::string> problems;  // one line each, naming the row
  bool ok() const { return problems.empty(); }
};

// False with *error only when the store cannot be read at all; problems
// found go into *report.
[[nodiscard]] bool VerifyRun(RunStore& store, const pb::ExperimentConfig& config,
                             VerifyReport* report, std::string* error);

}  // namespace forage::master

#endif  // FORAGE_MASTER_STORE_RUN_VERIFY_H_
