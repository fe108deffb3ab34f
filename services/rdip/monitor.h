// What the training plane reports, as `rdip monitor` and the `rdip train --workers` launcher
// show it: the latest LearnerMetrics, BufferStats and WorkerStats of every publisher (all
// TRANSIENT_LOCAL, so a monitor that joins late sees the latest at once), and heartbeats.
// Not thread-safe: one thread polls and prints.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "core/result.h"

namespace rdip::cli {

// One publisher's latest report, as named fields (the view and the CSV use the same names).
struct Report {
  std::string kind;  // "learner", "buffer", "worker"
  std::string key;   // its name
  std::vector<std::pair<std::string, double>> fields;
  double get(const std::string& name, double fallback = 0) const;
};

class PlaneMonitor {
 public:
  static Result<std::unique_ptr<PlaneMonitor>> create(const bus::BusOptions& options);
  ~PlaneMonitor();
  // Takes everything that arrived, waiting at most `wait_ms` for the first sample.
  void poll(int wait_ms);
  // Latest reports: learners, buffers, then workers, each sorted by key.
  std::vector<Report> reports() const;
  bool has(const std::string& kind) const;
  std::uint64_t heartbeats() const;

  // "kind key a=1 b=2 ..." per report.
  static std::string view(const std::vector<Report>& reports);
  static std::string csv_header();
  static std::string csv_rows(double t, const std::vector<Report>& reports);

  struct Impl;

 private:
  explicit PlaneMonitor(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rdip::cli
