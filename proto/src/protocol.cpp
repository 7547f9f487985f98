#include "forage/proto/protocol.h"

#include <algorithm>
#include <cmath>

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

namespace forage::proto {

double EstimatedResultBytes(const pb::ExperimentConfig& config, int trials) {
  // Upper bounds of the encoded sizes: a RobotMetrics is 3 doubles and 2
  // varints with their tags and length prefix (<= 42 bytes), a packed int32
  // at most 5 bytes, and a trial's own scalars under 128 bytes.
  const double nests = std::max(1, std::max(config.nests(), config.nest_positions_size()));
  const double minutes = std::ceil(std::max(0.0, config.length_seconds()) / 60.0) + 1;
  const double per_trial =
      128.0 + 48.0 * std::max(0, config.robots()) + 6.0 * nests + 6.0 * minutes;
  return 64.0 + per_trial * std::max(0, trials);
}

}  // namespace forage::proto
