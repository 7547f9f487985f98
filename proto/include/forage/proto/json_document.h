// Printing the JSON documents of reports.proto (and any other message)
// through protobuf's JSON mapping: proto field names, 64-bit integers as
// strings, unset optional fields left out, NaN / infinities as the strings
// "NaN" / "Infinity" / "-Infinity", one field per line.
#ifndef FORAGE_PROTO_JSON_DOCUMENT_H_
#define FORAGE_PROTO_JSON_DOCUMENT_H_

#include <google/protobuf/message.h>

#include <string>

#include "forage/proto/forage.pb.h"

namespace forage::proto {

// The schema names written into each document's `schema` field (docs/outputs.md).
inline constexpr char kSimRunSchema[] = "forage.sim-run/1";
inline constexpr char kCompareSchema[] = "forage.compare/2";
inline constexpr char kBestSchema[] = "forage.best/1";
inline constexpr char kProgressSchema[] = "forage.progress/1";
inline constexpr char kStatusSchema[] = "forage.status/1";

// `message` as JSON, ending with a newline. Throws std::runtime_error only if
// protobuf refuses the message, which a well-formed one never is.
std::string ToJsonDocument(const google::protobuf::Message& message);

// `message` as JSON on one line, ending with a newline (JSON Lines).
std::string ToJsonLine(const google::protobuf::Message& message);

// A copy of `config` with every unset singular field of it and of its
// sub-messages set to its default, so that a document records the whole
// setting, not just what its file wrote. The config's own genome is left as
// it is (absent = the default genome); repeated fields are copied unchanged;
// `nests` is the count in effect (1 for CPFA, else as written or the number of
// nest_positions).
pb::ExperimentConfig WithDefaultsFilled(const pb::ExperimentConfig& config);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_JSON_DOCUMENT_H_
