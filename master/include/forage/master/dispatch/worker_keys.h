// The CURVE keys of a run: a key directory made by `forage-master keygen`,
// or, for a loopback run without one, keys made for the run itself in
// RUN_DIR/keys, which its local workers (and workers started by hand on the
// same machine, with --keys RUN_DIR/keys) use.
//
// A key directory holds master.key and master.key_secret (the master's pair),
// worker.key and worker.key_secret (a pair the workers may share), and
// authorized_workers (the worker public keys the master admits, one per line).
#ifndef FORAGE_MASTER_DISPATCH_WORKER_KEYS_H_
#define FORAGE_MASTER_DISPATCH_WORKER_KEYS_H_

#include <string>

#include "forage/master/dispatch/dispatcher.h"

namespace forage::master {

// Makes DIR (0700 if new) with a master pair, a worker pair and
// authorized_workers listing the worker key. Refuses to overwrite any key.
[[nodiscard]] bool WriteKeyDirectory(const std::string& dir, std::string* error);

// Reads DIR/master.key_secret and DIR/authorized_workers.
[[nodiscard]] bool LoadServerKeys(const std::string& dir, CurveServer* out, std::string* error);

// Reads RUN_DIR/keys, made by an earlier session of the run, or (when it is
// missing or incomplete) makes it anew and reads it.
[[nodiscard]] bool MakeRunKeys(const std::string& run_dir, CurveServer* out, std::string* keys_dir,
                               std::string* error);

}  // namespace forage::master

#endif  // FORAGE_MASTER_DISPATCH_WORKER_KEYS_H_
