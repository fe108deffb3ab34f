// A service process for the real-time plane's end-to-end tests: started in the background with
// posix_spawn (no shell), stdout and stderr captured to unlinked files, stopped with SIGTERM (then
// SIGKILL after a grace period) by stop() or the destructor, so no test leaves a process behind.
// Also: the Cyclone loopback configuration every rt test uses.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace rdip::test {

// Points CYCLONEDDS_URI at deploy/cyclone/loopback.xml (children inherit it).
void use_loopback_cyclone();

// A fresh random rig-link key (docs/rig_protocol.md, "Key file") written to
// <tmp>/rdip_link_keys/<name>.<pid>.key with mode 0600; its path. For the bridge's and the rig's
// --link-key, so the tests run the link authenticated as it is deployed.
std::string make_link_key(const std::string& name);

// A DDS-Security folder made once per test process (libs/security init_folder, every role kind:
// bridge, controller, runner, recorder, observer, rig) in a temporary folder removed at exit.
const std::string& rt_security_dir();
// A service's options to join as `role` from rt_security_dir(): {"--security", DIR, "--identity", ROLE}.
std::vector<std::string> secure_as(const std::string& role);

// The number after "key": in a service's exit JSON (or -1 when the key is missing).
double json_number(const std::string& json, const std::string& key);
// argv a followed by b.
std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b);

class Process {
 public:
  explicit Process(const std::vector<std::string>& argv);
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process();

  bool started() const { return pid_ > 0; }
  // True while the process has not exited (non-blocking).
  bool running();
  // SIGTERM, wait up to grace_s, then SIGKILL. Returns the exit code (128 + N if killed by N).
  int stop(double grace_s = 5.0);
  // SIGKILL at once, as a crash would; the exit code (128 + 9).
  int kill();
  // Sends `sig` (e.g. SIGSTOP and SIGCONT: a process that stalls and resumes); false when not running.
  bool signal(int sig);
  // Waits for a natural exit up to timeout_s (then stops it); the exit code.
  int wait(double timeout_s);
  std::string out() const;
  std::string err() const;

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1, err_fd_ = -1;
  int exit_code_ = -1;
};

// The rig link as the tests start it, secured: a virtual rig on rig_port, then (100 ms on, its
// socket bound) a hardware bridge on rig_port + 1, over a fresh link key named key_name, both on
// `domain` and `prefix` as their DDS-Security identities (rig, bridge); rig_args and bridge_args
// are added to each (e.g. --x0, --no-realtime).
struct SecuredRigLink {
  SecuredRigLink(const std::string& key_name, const std::string& domain, const std::string& prefix, int rig_port,
                 const std::vector<std::string>& rig_args = {}, const std::vector<std::string>& bridge_args = {});
  std::string key;  // the link key's file (made before the processes that read it)
  Process rig, bridge;
};

}  // namespace rdip::test
