// The constants each model profile changes from the proto defaults
// (docs/fidelity.md): a profile is a documented set of model settings, so
// `model { profile: IANT_ARGOS_MPFA }` alone selects that model whole.
#ifndef FORAGE_PROTO_PROFILE_DEFAULTS_H_
#define FORAGE_PROTO_PROFILE_DEFAULTS_H_

#include <string>

#include "forage/proto/forage.pb.h"

namespace forage::proto {

// Sets every constant the message's profile defines and the message leaves
// unset to the profile's value; fields set in the message win. SPEC defines
// none, so a SPEC message is returned unchanged.
void ApplyProfileDefaults(pb::ModelConstants* model);

// The profile's constants as a text proto (empty for SPEC), for docs and tests.
std::string ProfileDefaultsText(pb::ModelProfile profile);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_PROFILE_DEFAULTS_H_
