// What forage-master's man page says beyond its commands and options.
#ifndef FORAGE_MASTER_SRC_MAN_PAGE_H_
#define FORAGE_MASTER_SRC_MAN_PAGE_H_

#include "forage/common/cli.h"

namespace forage::master {

// Examples, files and environment of forage-master(1).
cli::ManSections MasterManSections();

}  // namespace forage::master

#endif  // FORAGE_MASTER_SRC_MAN_PAGE_H_
