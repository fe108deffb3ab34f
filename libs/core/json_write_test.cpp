#include "core/json_write.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace rdip {
namespace {

// Plain containers on one line, containers of containers one item per line; members in the order
// set; the text parses back to the same document.
TEST(JsonWrite, LaysOutPlainContainersOnOneLine) {
  Json j;
  j["name"] = "a";
  j["rule"] = {{"tol", 0.15}, {"counts", {1, 2, 3}}};
  j["matrix"] = {{1.0, 0.5}, {0.25, 0.0}};
  j["checks"] = Json::array({{{"name", "x"}, {"passed", true}}});
  j["empty"] = Json::array();
  const std::string expected =
      "{\n"
      "  \"name\": \"a\",\n"
      "  \"rule\": {\"tol\": 0.15, \"counts\": [1, 2, 3]},\n"
      "  \"matrix\": [\n"
      "    [1.0, 0.5],\n"
      "    [0.25, 0.0]\n"
      "  ],\n"
      "  \"checks\": [\n"
      "    {\"name\": \"x\", \"passed\": true}\n"
      "  ],\n"
      "  \"empty\": []\n"
      "}";
  EXPECT_EQ(json_text(j), expected);
  EXPECT_EQ(Json::parse(json_text(j)), j);
  EXPECT_EQ(json_text(Json{{"a", 1}, {"b", false}}), "{\"a\": 1, \"b\": false}");
}

// Quotes, backslashes and control characters escaped; bytes that are not UTF-8 replaced, never
// thrown; NaN and infinities null.
TEST(JsonWrite, EscapesStringsAndWritesNonFiniteAsNull) {
  EXPECT_EQ(json_text(Json("a\"b\\c\td\n")), "\"a\\\"b\\\\c\\td\\n\"");
  EXPECT_EQ(json_text(Json(std::string("bell\x07") + '\0')), "\"bell\\u0007\\u0000\"");
  EXPECT_EQ(json_text(Json("ü")), "\"ü\"");
  EXPECT_EQ(json_text(Json("bad\xff")), "\"bad\xef\xbf\xbd\"");
  EXPECT_EQ(json_text(Json{std::nan(""), std::numeric_limits<double>::infinity(), 0.1}), "[null, null, 0.1]");
}

// decimals and significant read back what printf writes, so a report keeps its rounding.
TEST(JsonWrite, RoundsAsPrintfDoes) {
  EXPECT_EQ(decimals(2.0 / 3.0, 4), 0.6667);
  EXPECT_EQ(decimals(852.8449, 2), 852.84);
  EXPECT_EQ(significant(0.1 + 0.2), 0.3);
  EXPECT_EQ(significant(1234567.0, 3), 1230000.0);
  EXPECT_EQ(json_text(Json(decimals(1.0, 4))), "1.0");
  EXPECT_EQ(json_text(Json(significant(5.000000000000001))), "5.0");
  EXPECT_TRUE(std::isnan(decimals(std::nan(""), 4)));
}

}  // namespace
}  // namespace rdip
