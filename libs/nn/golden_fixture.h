// Reader of the golden fixtures that tests/golden/make_nn_fixtures.py writes (the format is
// described at the top of that script): named matrices, values listed column-major. Header-only
// test support; later golden tests (libs/tqc) reuse it.
#pragma once

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "core/result.h"

namespace rdip::nn {

struct GoldenFixture {
  std::string path;
  std::map<std::string, Eigen::MatrixXd> records;

  bool has(const std::string& name) const { return records.count(name) != 0; }
  // Precondition: has(name).
  const Eigen::MatrixXd& at(const std::string& name) const { return records.at(name); }
  double scalar(const std::string& name) const { return at(name)(0, 0); }
};

inline Result<GoldenFixture> load_golden_fixture(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{"golden fixture " + path + ": cannot open"};
  GoldenFixture fx;
  fx.path = path;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream header(line);
    std::string name;
    Eigen::Index rows = -1, cols = -1;
    if (!(header >> name >> rows >> cols) || rows < 0 || cols < 0) {
      return Error{"golden fixture " + path + ": bad record header '" + line + "'"};
    }
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index k = 0; k < rows * cols; ++k) {
      if (!(in >> m.data()[k])) {
        return Error{"golden fixture " + path + ": record '" + name + "' ends after " +
                     std::to_string(k) + " of " + std::to_string(rows * cols) + " values"};
      }
    }
    std::getline(in, line);  // rest of the last value line
    fx.records[name] = std::move(m);
  }
  return fx;
}

}  // namespace rdip::nn
