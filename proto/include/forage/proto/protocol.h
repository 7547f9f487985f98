// Constants and helpers of the master–worker protocol (proto/PROTOCOL.md):
// the protocol version, timing defaults, task keys, framing, and the build id
// that master and workers must share.
#ifndef FORAGE_PROTO_PROTOCOL_H_
#define FORAGE_PROTO_PROTOCOL_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "forage/proto/forage.pb.h"
#include "forage/proto/wire.pb.h"

namespace forage::proto {

// Bumped on any change to the meaning of a message.
inline constexpr uint32_t kProtocolVersion = 1;

inline constexpr int kHeartbeatMs = 1000;  // both ways
inline constexpr int kLiveness = 3;        // missed heartbeats before a peer is dead
inline constexpr int kReconnectInitialMs = 1000;
inline constexpr int kReconnectMaxMs = 32000;
// ZMQ_MAXMSGSIZE on both sides: a result of 1,000 trials of 1,000 robots is
// about 30 MB; larger frames disconnect the peer.
inline constexpr int64_t kMaxMessageBytes = 64ll << 20;
inline constexpr int kMaxTrialsPerTask = 100000;
// The largest GA the master runs: genomes per generation, and generations.
inline constexpr int kMaxPopulation = 100000;
inline constexpr int kMaxGenerations = 1000000;

// An upper estimate of the serialized size of a result of `trials` trials of
// `config` (per-robot metrics, per-nest and per-minute deliveries), bytes.
double EstimatedResultBytes(const pb::ExperimentConfig& config, int trials);

// The id of this build (version, git commit, build type). A master refuses
// workers of another build, because results must be bit-identical.
const std::string& BuildId();

// The key of an evaluation: (generation << 32) | individual.
inline uint64_t TaskId(int generation, int individual) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(generation)) << 32) |
         static_cast<uint32_t>(individual);
}
inline int TaskGeneration(uint64_t id) { return static_cast<int>(id >> 32); }
inline int TaskIndividual(uint64_t id) { return static_cast<int>(id & 0xffffffffu); }

// Serializes `envelope` after setting its protocol_version.
std::string Frame(pb::Envelope& envelope);

// Parses one frame. False (and *why) when it does not parse, has no body, or
// has another protocol version — in which case *version_mismatch is set and
// *envelope holds what could be read.
[[nodiscard]] bool Unframe(std::string_view bytes, pb::Envelope* envelope, bool* version_mismatch,
                           std::string* why);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_PROTOCOL_H_
