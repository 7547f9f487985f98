// Writing the JSON that forage's HTML pages carry inline (the replay and the
// run report): strings escaped so that no text can close the page's <script>
// element, numbers in their shortest round-trip form, NaN and infinities as
// null. For documents with a schema of their own, use protobuf's JSON
// mapping (forage/proto/json_document.h) instead.
#ifndef FORAGE_COMMON_JSON_WRITER_H_
#define FORAGE_COMMON_JSON_WRITER_H_

#include <cstdint>
#include <string>
#include <vector>

namespace forage::json {

// `text` as a JSON string literal, quotes included; '<' is written \u003c.
std::string String(const std::string& text);

// `value` in the shortest form that reads back as the same double; null when
// it is not finite.
std::string Number(double value);

// A JSON array of `values`.
std::string Numbers(const std::vector<double>& values);
std::string Integers(const std::vector<int64_t>& values);
std::string Strings(const std::vector<std::string>& values);

// An object built key by key, in order.
class Object {
 public:
  Object& Raw(const std::string& key, const std::string& json);  // `json` is already JSON
  Object& Number(const std::string& key, double value);
  Object& Integer(const std::string& key, int64_t value);
  Object& Text(const std::string& key, const std::string& value);
  Object& Bool(const std::string& key, bool value);
  std::string Close() const { return out_ + "}"; }

 private:
  std::string out_ = "{";
};

}  // namespace forage::json

#endif  // FORAGE_COMMON_JSON_WRITER_H_
