#include "core/json_text.h"

#include <gtest/gtest.h>

namespace rdip {
namespace {

// Quotes, backslashes and every control character are escaped; the rest passes through.
TEST(JsonText, EscapesWhatJsonForbidsInAString) {
  EXPECT_EQ(json_string("plain/path.rdpol"), "\"plain/path.rdpol\"");
  EXPECT_EQ(json_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(json_string("tab\there\nnew\rret"), "\"tab\\there\\nnew\\rret\"");
  EXPECT_EQ(json_string(std::string("bell\x07" "zero") + '\0' + "end"), std::string("\"bell\\u0007zero\\u0000end\""));
  EXPECT_EQ(json_string("ü"), "\"ü\"");  // UTF-8 bytes as they are
}

}  // namespace
}  // namespace rdip
