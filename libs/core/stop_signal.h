// SIGINT and SIGTERM call stop() on a service (STYLE.md: the signal handler only triggers it).
// install() comes first in main, before the service exists, so that a signal during start-up is
// remembered and stops the service the moment attach() gives it (a Fast DDS participant must be
// deleted on the way out, or it leaves files in /dev/shm). Service::stop() must be
// async-signal-safe: setting an atomic flag, waking a guard condition.
#pragma once

#include <atomic>
#include <csignal>

namespace rdip {

template <class Service>
class StopOnSignal {
 public:
  static void install() {
    std::signal(SIGINT, &on_signal);
    std::signal(SIGTERM, &on_signal);
  }
  static void attach(Service* s) {
    service_.store(s);
    if (requested_) s->stop();
  }
  static void detach() { service_.store(nullptr); }
  static bool requested() { return requested_ != 0; }

 private:
  static void on_signal(int) {
    requested_ = 1;
    if (Service* s = service_.load()) s->stop();
  }
  static inline std::atomic<Service*> service_{nullptr};
  static inline volatile std::sig_atomic_t requested_ = 0;
};

}  // namespace rdip
