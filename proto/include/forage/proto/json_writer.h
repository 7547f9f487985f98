// A minimal streaming JSON writer: enough for reports and exports, with exact
// numbers (shortest round-trip form) and NaN / infinity written as null.
#ifndef FORAGE_PROTO_JSON_WRITER_H_
#define FORAGE_PROTO_JSON_WRITER_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace forage::proto {

class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(std::string_view key);
  JsonWriter& String(std::string_view value);
  JsonWriter& Number(double value);
  JsonWriter& Integer(int64_t value);
  JsonWriter& Unsigned(uint64_t value);
  JsonWriter& Bool(bool value);

  const std::string& str() const { return out_; }

 private:
  void Separate();
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
};

}  // namespace forage::proto

#endif  // FORAGE_PROTO_JSON_WRITER_H_
