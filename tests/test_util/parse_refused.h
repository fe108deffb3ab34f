// For the tables of bad option values of one CLI11 parser, in-process: each argv (flags only) is
// refused by `parse` with a CLI::ParseError whose text contains the words given beside it.
#pragma once

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace rdip::test {

template <class Parse>
void expect_parse_refused(Parse parse, const std::vector<std::pair<std::vector<std::string>, std::string>>& cases) {
  for (const auto& [argv, says] : cases) {
    try {
      parse(argv);
      ADD_FAILURE() << argv[0] << " was taken";
    } catch (const CLI::ParseError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  }
}

}  // namespace rdip::test
