// The inline JSON of the HTML pages (json_writer.h): no text can close the
// page's <script>, numbers read back as the same double, non-finite values
// are null, and objects keep their keys in order.
#include "forage/common/json_writer.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "forage/common/decimal.h"

namespace forage {
namespace {

TEST_CASE("a JSON string escapes quotes, backslashes, control characters and '<'",
          "[common][json]") {
  CHECK(json::String("plain") == "\"plain\"");
  CHECK(json::String("a \"quoted\" \\ path") == "\"a \\\"quoted\\\" \\\\ path\"");
  CHECK(json::String("line\nnext\ttab") == "\"line\\nnext\\u0009tab\"");
  // A config text holding "</script>" cannot end the page's script element.
  const std::string escaped = json::String("name: \"</script><b>\"");
  CHECK(escaped.find('<') == std::string::npos);
  CHECK(escaped == "\"name: \\\"\\u003c/script>\\u003cb>\\\"\"");
  CHECK(json::String(std::string("nul\0byte", 8)) == "\"nul\\u0000byte\"");
}

TEST_CASE("JSON numbers are the shortest that read back, and null when not finite",
          "[common][json]") {
  CHECK(json::Number(0.1) == "0.1");
  CHECK(json::Number(-2.5e-7) == "-2.5e-07");
  CHECK(json::Number(1.0 / 3.0) == "0.3333333333333333");
  CHECK(std::stod(json::Number(1.0 / 3.0)) == 1.0 / 3.0);
  CHECK(json::Number(std::nan("")) == "null");
  CHECK(json::Number(std::numeric_limits<double>::infinity()) == "null");
  CHECK(json::Numbers({1, std::nan(""), 2.25}) == "[1,null,2.25]");
  CHECK(json::Numbers({}) == "[]");
  CHECK(json::Integers({-3, 0, 9007199254740993}) == "[-3,0,9007199254740993]");
  CHECK(json::Strings({"a", "<"}) == "[\"a\",\"\\u003c\"]");
}

TEST_CASE("a JSON object keeps its keys in the order they were added", "[common][json]") {
  const std::string o = json::Object()
                            .Text("name", "run <1>")
                            .Integer("n", 3)
                            .Number("rate", 0.5)
                            .Bool("done", false)
                            .Raw("list", "[1,2]")
                            .Close();
  // One key a line, so that a page's data reads (and diffs) key by key.
  CHECK(o ==
        "{\"name\":\"run \\u003c1>\",\n\"n\":3,\n\"rate\":0.5,\n\"done\":false,\n\"list\":[1,2]}");
  CHECK(json::Object().Close() == "{}");
}

TEST_CASE("ShortestDecimal round-trips every double it is given", "[common][decimal]") {
  for (double v : {0.0, -0.0, 1.0, 0.1, 0.504, 1e-300, 1.7976931348623157e308, 3.14159265358979,
                   2.0 / 3.0, 123456789.125}) {
    INFO(v);
    const std::string text = common::ShortestDecimal(v);
    CHECK(std::stod(text) == v);
    CHECK(text.size() <= 24);
  }
  CHECK(common::ShortestDecimal(0.504) == "0.504");
  CHECK(common::ShortestDecimal(100.0) == "100");
}

}  // namespace
}  // namespace forage
