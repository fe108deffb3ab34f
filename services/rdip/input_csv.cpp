#include "input_csv.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/format.h"

namespace rdip::cli {

namespace {

std::string_view trim(std::string_view s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_cells(std::string_view line) {
  std::vector<std::string_view> cells;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

}  // namespace

std::optional<double> parse_number(std::string_view text) { return number_in(trim(text)); }

Result<model::InputSignal> parse_input_csv(std::string_view text, std::string_view source,
                                           double dt) {
  const std::string src(source);
  int line_no = 0;
  auto error = [&](const std::string& what) {
    return Error{src + ":" + std::to_string(line_no) + ": " + what};
  };

  std::vector<std::string_view> header;
  std::size_t u_col = 0, t_col = 0;
  std::string t_name;  // as the header spells it, for messages
  model::InputSignal input;

  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line = trim(text.substr(pos, nl - pos));
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    if (line.empty()) continue;
    // Not text (a binary file given by mistake): said so, not quoted back byte for byte.
    if (std::any_of(line.begin(), line.end(), [](char ch) {
          const auto u = static_cast<unsigned char>(ch);
          return (u < 0x20 && ch != '\t' && ch != '\r') || u == 0x7f;
        }))
      return error("not a text CSV file (control bytes on this line)");
    const std::vector<std::string_view> cells = split_cells(line);

    if (header.empty()) {
      bool have_u = false;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const std::string name(cells[i]);
        if (name == "u") {
          if (have_u) return error("column 'u' given twice");
          have_u = true;
          u_col = i;
        } else if (name == "t" || name == "t_start") {
          if (!t_name.empty())
            return error("time column given twice ('" + t_name + "' and '" + name + "')");
          t_name = name;
          t_col = i;
        } else {
          return error("unknown column '" + name + "' (expected u and t or t_start)");
        }
      }
      if (!have_u) return error("missing column 'u'");
      if (t_name.empty()) return error("missing time column 't' (or 't_start')");
      header = cells;
      continue;
    }

    if (cells.size() != header.size())
      return error("expected " + std::to_string(header.size()) + " cells, got " +
                   std::to_string(cells.size()));
    const std::optional<double> t = parse_number(cells[t_col]);
    const std::optional<double> u = parse_number(cells[u_col]);
    if (!t) return error(t_name + " '" + std::string(cells[t_col]) + "' is not a number");
    if (!u) return error("u '" + std::string(cells[u_col]) + "' is not a number");
    if (!std::isfinite(*t)) return error(t_name + " must be finite, got " + format_number(*t));
    if (!std::isfinite(*u)) return error("u must be finite, got " + format_number(*u));
    if (input.empty() && *t != 0.0) return error("the first time must be 0, got " + format_number(*t));
    if (!input.empty() && !(*t > input.back().t_start))
      return error("times must increase, got " + format_number(*t) + " after " + format_number(input.back().t_start));
    if (model::whole_steps(*t, dt) < 0)
      return error("time " + format_number(*t) + " s is not a multiple of dt (" + format_number(dt) + " s)");
    input.push_back({*t, *u});
  }

  if (header.empty())
    return Error{src + ": empty file: expected a header with columns u and t (or t_start)"};
  if (input.empty()) return Error{src + ": no data rows after the header"};
  return input;
}

Result<model::InputSignal> load_input_csv(const std::string& path, double dt) {
  std::ifstream in(path);
  if (!in) return Error{"cannot read input file '" + path + "': " + std::strerror(errno)};
  std::stringstream text;
  text << in.rdbuf();
  return parse_input_csv(text.str(), path, dt);
}

}  // namespace rdip::cli
