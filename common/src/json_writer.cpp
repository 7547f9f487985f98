#include "forage/common/json_writer.h"

#include <cmath>
#include <cstdio>

#include "forage/common/decimal.h"

namespace forage::json {

std::string String(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c < 0x20 || c == '<') {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
      out += buffer;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string Number(double value) {
  return std::isfinite(value) ? common::ShortestDecimal(value) : "null";
}

namespace {

template <typename T, typename Format>
std::string List(const std::vector<T>& values, Format format) {
  std::string out = "[";
  for (size_t i = 0; i < values.size(); ++i) out += (i > 0 ? "," : "") + format(values[i]);
  return out + "]";
}

}  // namespace

std::string Numbers(const std::vector<double>& values) {
  return List(values, [](double v) { return Number(v); });
}
std::string Integers(const std::vector<int64_t>& values) {
  return List(values, [](int64_t v) { return std::to_string(v); });
}
std::string Strings(const std::vector<std::string>& values) {
  return List(values, [](const std::string& v) { return String(v); });
}

Object& Object::Raw(const std::string& key, const std::string& json) {
  out_ += (out_.size() > 1 ? ",\n" : "") + String(key) + ":" + json;
  return *this;
}
Object& Object::Number(const std::string& key, double value) {
  return Raw(key, json::Number(value));
}
Object& Object::Integer(const std::string& key, int64_t value) {
  return Raw(key, std::to_string(value));
}
Object& Object::Text(const std::string& key, const std::string& value) {
  return Raw(key, String(value));
}
Object& Object::Bool(const std::string& key, bool value) {
  return Raw(key, value ? "true" : "false");
}

}  // namespace forage::json
