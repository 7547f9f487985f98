// What the man pages of forage-sim and forage-worker say beyond their
// commands and options (cli::ManPage adds those and the exit status).
#ifndef FORAGE_WORKER_CLI_MAN_PAGES_H_
#define FORAGE_WORKER_CLI_MAN_PAGES_H_

#include "forage/common/cli.h"

namespace forage::worker {

cli::ManSections SimManSections();     // forage-sim(1)
cli::ManSections WorkerManSections();  // forage-worker(1)

}  // namespace forage::worker

#endif  // FORAGE_WORKER_CLI_MAN_PAGES_H_
