#include "input_csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace rdip::cli {
namespace {

constexpr double kDt = 1e-3;

model::InputSignal parse_ok(std::string_view text) {
  auto r = parse_input_csv(text, "in.csv", kDt);
  EXPECT_TRUE(r.ok()) << r.message();
  return r.ok() ? *r : model::InputSignal{};
}

std::string parse_error(std::string_view text) {
  auto r = parse_input_csv(text, "in.csv", kDt);
  EXPECT_FALSE(r.ok()) << "parsed: " << text;
  return r.ok() ? "" : r.message();
}

void expect_signal(const model::InputSignal& got, const model::InputSignal& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].t_start, want[i].t_start) << "row " << i;
    EXPECT_EQ(got[i].u, want[i].u) << "row " << i;
  }
}

TEST(ParseNumber, AcceptsWholeNumbersOnly) {
  EXPECT_EQ(parse_number("1.5"), 1.5);
  EXPECT_EQ(parse_number(" -2e-3 "), -2e-3);
  EXPECT_EQ(parse_number("+4"), 4.0);
  EXPECT_FALSE(parse_number(""));
  EXPECT_FALSE(parse_number("1.5x"));
  EXPECT_FALSE(parse_number("1,5"));
  EXPECT_FALSE(parse_number("+-1"));
  EXPECT_FALSE(parse_number("abc"));
  EXPECT_TRUE(std::isnan(*parse_number("nan")));  // finiteness is the caller's call
}

TEST(InputCsv, ReadsEitherTimeColumnInEitherOrder) {
  const model::InputSignal want{{0.0, 1.5}, {0.25, -2.0}, {1.0, 0.0}};
  expect_signal(parse_ok("t_start,u\n0,1.5\n0.25,-2\n1,0\n"), want);
  expect_signal(parse_ok("u,t\n1.5,0\n-2,0.25\n0,1\n"), want);
  expect_signal(parse_ok("t,u\n0,1.5\n0.25,-2\n1,0"), want);  // no final newline
}

TEST(InputCsv, ToleratesSpreadsheetFormatting) {
  expect_signal(parse_ok("\r\n t , u \r\n0, 3\r\n\r\n0.002 ,4\r\n\n"), {{0.0, 3.0}, {0.002, 4.0}});
}

TEST(InputCsv, TimesBeyondAnyDurationAreAllowed) {
  expect_signal(parse_ok("t,u\n0,1\n100,2\n"), {{0.0, 1.0}, {100.0, 2.0}});
}

TEST(InputCsv, ErrorsNameTheSourceLineAndProblem) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"", "in.csv: empty file: expected a header with columns u and t (or t_start)"},
      {"\n  \n", "in.csv: empty file: expected a header with columns u and t (or t_start)"},
      {"t,u\n", "in.csv: no data rows after the header"},
      {"t\n0\n", "in.csv:1: missing column 'u'"},
      {"u\n0\n", "in.csv:1: missing time column 't' (or 't_start')"},
      {"t,u,v\n0,1,2\n", "in.csv:1: unknown column 'v' (expected u and t or t_start)"},
      {"t,u,u\n", "in.csv:1: column 'u' given twice"},
      {"t,t_start,u\n", "in.csv:1: time column given twice ('t' and 't_start')"},
      {"t,u\n0,1\n0.1\n", "in.csv:3: expected 2 cells, got 1"},
      {"t,u\n0,1\n0.1,x\n", "in.csv:3: u 'x' is not a number"},
      {"t_start,u\n0,1\n,1\n", "in.csv:3: t_start '' is not a number"},
      {"t,u\n0,nan\n", "in.csv:2: u must be finite, got nan"},
      {"t,u\n0,1\ninf,1\n", "in.csv:3: t must be finite, got inf"},
      {"t,u\n0.5,1\n", "in.csv:2: the first time must be 0, got 0.5"},
      {"t,u\n0,1\n0.2,1\n0.1,1\n", "in.csv:4: times must increase, got 0.1 after 0.2"},
      {"t,u\n0,1\n0.2,1\n0.2,1\n", "in.csv:4: times must increase, got 0.2 after 0.2"},
      {"t,u\n0,1\n0.0005,1\n", "in.csv:3: time 0.0005 s is not a multiple of dt (0.001 s)"},
      {"RDIPPOL\x01\x02\n", "in.csv:1: not a text CSV file (control bytes on this line)"},
  };
  for (const Case& c : cases) EXPECT_EQ(parse_error(c.text), c.message) << c.text;
}

TEST(InputCsv, LoadsAFileAndReportsAMissingOne) {
  const std::string path = testing::TempDir() + "input_csv_test_load.csv";
  std::ofstream(path) << "t,u\n0,7\n";
  auto r = load_input_csv(path, kDt);
  ASSERT_TRUE(r.ok()) << r.message();
  expect_signal(*r, {{0.0, 7.0}});

  auto missing = load_input_csv(path + ".absent", kDt);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.message(),
            "cannot read input file '" + path + ".absent': No such file or directory");
}

}  // namespace
}  // namespace rdip::cli
