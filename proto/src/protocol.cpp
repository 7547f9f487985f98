#include "forage/proto/protocol.h"

#include "forage_build_id.h"  // generated: FORAGE_BUILD_ID (cmake/build_id.cmake)

namespace forage::proto {

const std::string& BuildId() {
  static const std::string id = FORAGE_BUILD_ID;
  return id;
}

std::string Frame(pb::Envelope& envelope) {
  envelope.set_protocol_version(kProtocolVersion);
  return envelope.SerializeAsString();
}

bool Unframe(std::string_view bytes, pb::Envelope* envelope, bool* version_mismatch,
             std::string* why) {
  *version_mismatch = false;
  if (!envelope->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    *why = "frame of " + std::to_string(bytes.size()) + " bytes is not a forage Envelope";
    return false;
  }
  if (envelope->protocol_version() != kProtocolVersion) {
    *version_mismatch = true;
    *why = "protocol version " + std::to_string(envelope->protocol_version()) +
           " (this build speaks " + std::to_string(kProtocolVersion) + ")";
    return false;
  }
  if (envelope->body_case() == pb::Envelope::BODY_NOT_SET) {
    *why = "envelope without a message";
    return false;
  }
  return true;
}

}  // namespace forage::proto
