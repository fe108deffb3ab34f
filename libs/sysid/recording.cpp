#include "sysid/recording.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <sstream>

#include "core/binary_io.h"
#include "core/format.h"

namespace rdip::sysid {

namespace {

constexpr const char* kMagic = "# rdip recording v1";

std::string one_line(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (c == '\n' || c == '\r') c = ' ';
  return out;
}

}  // namespace

const std::vector<std::string>& csv_columns() {
  static const std::vector<std::string> c{"t",      "seq",    "theta", "alpha", "beta", "dtheta",
                                          "dalpha", "dbeta",  "u_cmd", "u",     "flags"};
  return c;
}

std::string csv_header(const Recording& r) {
  std::string h = std::string(kMagic) + "\n";
  h += "# rig: " + one_line(r.rig) + "\n";
  h += "# excitation: " + one_line(r.excitation) + "\n";
  h += "# note: " + one_line(r.note) + "\n";
  for (std::size_t i = 0; i < csv_columns().size(); ++i) h += (i ? "," : "") + csv_columns()[i];
  return h + "\n";
}

std::string csv_row(const Sample& s) {
  char buf[400];
  std::snprintf(buf, sizeof buf, "%.6f,%llu,%.9g,%.9g,%.9g,%.7g,%.7g,%.7g,%.7g,%.7g,%u\n", s.t,
                static_cast<unsigned long long>(s.seq), s.theta, s.alpha, s.beta, s.dtheta, s.dalpha, s.dbeta,
                s.u_cmd, s.u, s.flags);
  return buf;
}

Status write_csv(const Recording& r, const std::string& path) {
  std::string text = csv_header(r);
  for (const auto& s : r.samples) text += csv_row(s);
  return write_text_atomically(path, text);
}

Result<CsvRecordingWriter> CsvRecordingWriter::open(const std::string& path, const Recording& header) {
  std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) return Error{"cannot write " + tmp + ": " + std::strerror(errno)};
  const std::string h = csv_header(header);
  if (std::fputs(h.c_str(), f) < 0) {
    std::fclose(f);
    std::remove(tmp.c_str());
    return Error{"cannot write " + tmp + ": " + std::strerror(errno)};
  }
  return CsvRecordingWriter(path, std::move(tmp), f);
}

CsvRecordingWriter::CsvRecordingWriter(CsvRecordingWriter&& o) noexcept
    : path_(std::move(o.path_)), tmp_(std::move(o.tmp_)), f_(o.f_), rows_(o.rows_) {
  o.f_ = nullptr;
}

CsvRecordingWriter::~CsvRecordingWriter() {
  if (f_) {
    std::fclose(f_);
    std::remove(tmp_.c_str());
  }
}

Status CsvRecordingWriter::append(const Sample& s) {
  if (!f_) return Error{"recording " + path_ + " is already finished"};
  if (std::fputs(csv_row(s).c_str(), f_) < 0) return Error{"cannot write " + tmp_ + ": " + std::strerror(errno)};
  ++rows_;
  return {};
}

Status CsvRecordingWriter::finish() {
  if (!f_) return Error{"recording " + path_ + " is already finished"};
  std::FILE* f = f_;
  f_ = nullptr;
  const bool ok = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const int err = errno;
  std::fclose(f);
  if (!ok || std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    std::remove(tmp_.c_str());
    return Error{"cannot write " + path_ + ": " + std::strerror(ok ? errno : err)};
  }
  return {};
}

Result<Recording> read_csv(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return Error{bytes.message()};
  return parse_csv(std::string(bytes->begin(), bytes->end()), path);
}

Result<Recording> parse_csv(const std::string& text, const std::string& source) {
  Recording r;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool have_columns = false;
  const auto& want = csv_columns();
  auto where = [&]() { return source + ":" + std::to_string(line_no); };
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      auto meta = [&](const char* key, std::string& out) {
        const std::string prefix = std::string("# ") + key + ": ";
        if (line.rfind(prefix, 0) == 0) out = line.substr(prefix.size());
      };
      meta("rig", r.rig);
      meta("excitation", r.excitation);
      meta("note", r.note);
      continue;
    }
    std::vector<std::string> fields;
    std::stringstream ls(line);
    std::string f;
    while (std::getline(ls, f, ',')) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    if (!have_columns) {
      for (const auto& w : want)
        if (std::find(fields.begin(), fields.end(), w) == fields.end())
          return Error{where() + ": wrong columns: '" + w + "' is missing (a recording has " + [&] {
                         std::string s;
                         for (const auto& c : want) s += (s.empty() ? "" : ",") + c;
                         return s;
                       }() + ")"};
      for (const auto& g : fields)
        if (std::find(want.begin(), want.end(), g) == want.end())
          return Error{where() + ": wrong columns: unknown column '" + g + "'"};
      if (fields != want) return Error{where() + ": wrong columns: the columns are out of order"};
      have_columns = true;
      continue;
    }
    if (fields.size() != want.size())
      return Error{where() + ": " + std::to_string(fields.size()) + " fields, the header has " +
                   std::to_string(want.size())};
    double v[11];
    for (std::size_t i = 0; i < fields.size(); ++i) {
      char* end = nullptr;
      errno = 0;
      v[i] = std::strtod(fields[i].c_str(), &end);
      if (fields[i].empty() || *end != '\0')
        return Error{where() + ": column '" + want[i] + "': '" + fields[i] + "' is not a number"};
      if (!std::isfinite(v[i]))
        return Error{where() + ": column '" + want[i] + "' is " + fields[i] + " (NaN and Inf are not measurements)"};
    }
    Sample s{v[0], static_cast<std::uint64_t>(v[1]), v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9],
             static_cast<std::uint32_t>(v[10])};
    if (!r.samples.empty() && !(s.t > r.samples.back().t))
      return Error{where() + ": time " + format_number(s.t) + " does not increase (previous " +
                   format_number(r.samples.back().t) + ")"};
    r.samples.push_back(s);
  }
  if (!have_columns) return Error{source + ": wrong columns: no column line (is this a recording?)"};
  return r;
}

std::vector<std::string> check_recording(const Recording& r, const RecordingChecks& c) {
  std::vector<std::string> p;
  const auto& s = r.samples;
  if (s.size() < 2) return {"too short: " + std::to_string(s.size()) + " samples"};
  const double length = s.back().t - s.front().t;
  if (length < c.min_duration)
    p.push_back("too short: " + format_number(length, 4) + " s, identification needs at least " +
                format_number(c.min_duration) + " s");
  int gaps = 0;
  for (std::size_t i = 1; i < s.size(); ++i) {
    const double dt = s[i].t - s[i - 1].t;
    if (dt > c.max_gap && gaps++ < 3)
      p.push_back("gap of " + format_number(dt * 1e3, 4) + " ms at t = " + format_number(s[i - 1].t, 6) + " s");
  }
  if (gaps > 3) p.push_back("... " + std::to_string(gaps) + " gaps in all");
  int flagged = 0;
  std::size_t first_flagged = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i].flags & c.bad_flags && flagged++ == 0) first_flagged = i;
  if (flagged)
    p.push_back(std::to_string(flagged) + " samples flagged as not measured (rig link lost), the first at t = " +
                format_number(s[first_flagged].t, 6) + " s");
  // Saturation: a pendulum angle pinned at its largest or smallest value for saturation_time in a
  // row (a free swing turns at its extremes within milliseconds). Not theta: the arm is driven and
  // rests at its extremes by design.
  struct Ch { const char* name; double Sample::*m; };
  for (Ch ch : {Ch{"alpha", &Sample::alpha}, Ch{"beta", &Sample::beta}}) {
    double lo = s[0].*ch.m, hi = lo;
    for (const auto& x : s) lo = std::min(lo, x.*ch.m), hi = std::max(hi, x.*ch.m);
    if (hi - lo < 1e-9) {
      p.push_back(std::string(ch.name) + " never changes: a dead or saturated encoder");
      continue;
    }
    std::size_t run_start = 0;
    for (std::size_t i = 1; i <= s.size(); ++i) {
      if (i < s.size() && s[i].*ch.m == s[run_start].*ch.m) continue;
      const double v = s[run_start].*ch.m;
      const double held = s[i - 1].t - s[run_start].t;
      if ((v == lo || v == hi) && held >= c.saturation_time) {
        p.push_back(std::string(ch.name) + " is saturated: pinned at its " + (v == hi ? "largest" : "smallest") +
                    " value " + format_number(v, 6) + " rad for " + format_number(held, 4) + " s from t = " +
                    format_number(s[run_start].t, 6) + " s");
        break;
      }
      run_start = i;
    }
  }
  return p;
}

}  // namespace rdip::sysid
