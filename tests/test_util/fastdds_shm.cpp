#include "test_util/fastdds_shm.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace rdip::test {

bool is_fastdds_shm(const std::string& n) {
  return n.find("fastrtps_") != std::string::npos || n.find("fast_datasharing") != std::string::npos;
}

std::set<std::string> fastdds_shm_mapped_by(pid_t pid) {
  std::set<std::string> s;
  std::ifstream in("/proc/" + std::to_string(pid) + "/maps");
  for (std::string line; std::getline(in, line);)
    if (const auto at = line.find("/dev/shm/"); at != std::string::npos) {
      std::string n = line.substr(at + 9);
      if (const auto sp = n.find(' '); sp != std::string::npos) n.resize(sp);  // " (deleted)"
      if (is_fastdds_shm(n)) s.insert(n);
    }
  return s;
}

std::set<std::string> fastdds_port_files(int domain) {
  std::set<std::string> s;
  const std::string stem = "fastrtps_port";
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string n = e.path().filename().string();
    const auto at = n.find(stem);
    if (at == std::string::npos) continue;
    const int port = std::atoi(n.c_str() + at + stem.size());
    if (port >= 7400 + 250 * domain && port < 7400 + 250 * (domain + 1)) s.insert(n);
  }
  return s;
}

}  // namespace rdip::test
