// A rig recording: the bridge's State stream at 1 kHz with the Command that drove it, and the
// excitation used (docs/sysid.md, "Recording files"). Plain data plus CSV I/O and the checks
// that identification needs (gaps, NaN, too short, saturated encoders, wrong columns).
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "core/result.h"

namespace rdip::sysid {

// One State sample. Angles are the bridge's (from encoder counts, not wrapped: alpha = 0 is up,
// the pendulums hang at alpha = -pi); rates are the bridge's windowed differences (lagged: the
// identification differentiates the angles itself).
struct Sample {
  double t = 0;            // [s] rig time since the first sample
  std::uint64_t seq = 0;   // bridge loop count
  double theta = 0, alpha = 0, beta = 0;     // [rad]
  double dtheta = 0, dalpha = 0, dbeta = 0;  // [rad/s]
  double u_cmd = 0;        // latest commanded arm acceleration [rad/s^2]
  double u = 0;            // what the bridge applied (after its limits) [rad/s^2]
  std::uint32_t flags = 0; // the bridge's STATE_FLAG_* bits
};

struct Recording {
  std::string rig;         // the rig name (DDS key)
  std::string excitation;  // the excitation spec that drove it (excitation.h), "none" if external
  std::string note;        // free text (what was recorded, by whom)
  std::vector<Sample> samples;
};

// The column names, in file order. A file must have exactly these columns.
const std::vector<std::string>& csv_columns();

// "# key: value" header lines, the column line, then one row per sample.
std::string csv_header(const Recording& r);
std::string csv_row(const Sample& s);
// Writes the whole recording atomically (a failed write leaves an existing file untouched).
Status write_csv(const Recording& r, const std::string& path);

// Streams rows to PATH.tmp.<pid> and renames it to PATH on finish(): a recorder stopped midway
// never leaves a half file under the final name. Not thread-safe.
class CsvRecordingWriter {
 public:
  static Result<CsvRecordingWriter> open(const std::string& path, const Recording& header);
  CsvRecordingWriter(CsvRecordingWriter&& o) noexcept;
  CsvRecordingWriter& operator=(CsvRecordingWriter&&) = delete;
  ~CsvRecordingWriter();  // without finish(): removes the temporary file
  Status append(const Sample& s);
  Status finish();
  std::uint64_t rows() const { return rows_; }

 private:
  CsvRecordingWriter(std::string path, std::string tmp, std::FILE* f) : path_(std::move(path)), tmp_(std::move(tmp)), f_(f) {}
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
  std::uint64_t rows_ = 0;
};

// Parses a recording. Errors name the file, line and column: a missing or unknown column, a
// field that is not a number, NaN or Inf, time not increasing.
Result<Recording> read_csv(const std::string& path);
Result<Recording> parse_csv(const std::string& text, const std::string& source = "<string>");

// What identification requires of a recording.
struct RecordingChecks {
  double min_duration = 2.0;       // [s]
  double max_gap = 0.0025;         // [s] a sample interval longer than this is a gap
  double saturation_time = 0.1;    // [s] an angle pinned at its extreme this long is saturated
  std::uint32_t bad_flags = 16;    // STATE_FLAG_RIG_LINK_LOST: samples that are not measurements
};
// Every problem found, each naming what and where (time in s); empty when usable.
std::vector<std::string> check_recording(const Recording& r, const RecordingChecks& c = {});

}  // namespace rdip::sysid
