// Fast DDS's files in /dev/shm, for the tests that check the training plane uses and leaves none
// (deploy/qos: UDP only) or that what it used is gone.
#pragma once

#include <sys/types.h>

#include <set>
#include <string>

namespace rdip::test {

// Fast DDS's files in /dev/shm (segments, ports and their locks, data-sharing pools), by name.
bool is_fastdds_shm(const std::string& name);

// Those that process `pid` maps now (names in /dev/shm; a removed one too).
std::set<std::string> fastdds_shm_mapped_by(pid_t pid);

// The port files of DDS domain `domain` in /dev/shm (ports 7400 + 250 d to 7400 + 250 d + 249,
// their lock files too): a test with a domain of its own owns them.
std::set<std::string> fastdds_port_files(int domain);

}  // namespace rdip::test
