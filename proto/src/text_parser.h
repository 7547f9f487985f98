// Parsing a text proto with every parser error turned into a ConfigError.
#ifndef FORAGE_PROTO_TEXT_PARSER_H_
#define FORAGE_PROTO_TEXT_PARSER_H_

#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

#include <string>
#include <string_view>
#include <vector>

#include "forage/proto/config_error.h"

namespace forage::proto {

// Parses `text` into *message (cleared first), strictly: unknown fields, wrong
// types, out-of-range numbers, unknown enum values and repeated singular fields
// are errors. Records where each field is written into *tree (which must be
// fresh). Appends each error at its 1-based position, naming the field being
// parsed there, and returns false if there was any.
bool ParseTextProto(std::string_view text, const std::string& file,
                    google::protobuf::Message* message,
                    google::protobuf::TextFormat::ParseInfoTree* tree,
                    std::vector<ConfigError>* errors);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_TEXT_PARSER_H_
