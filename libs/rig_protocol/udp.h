// A non-blocking IPv4 UDP socket (RAII). Thread-compatible. Errors are values; recv and send
// never allocate, so the bridge's and the rig's loops may call them every cycle.
#pragma once

#include <netinet/in.h>

#include <cstdint>
#include <span>
#include <string>

#include "core/result.h"

namespace rdip::rig {

struct Endpoint {
  sockaddr_in addr{};
  bool valid = false;
};

// "127.0.0.1:5000" (for messages; allocates).
std::string to_string(const Endpoint& e);

// "127.0.0.1", 5000 -> Endpoint; an error names the address when it is not dotted IPv4.
Result<Endpoint> make_endpoint(const std::string& ip, int port);

class UdpSocket {
 public:
  // Binds to ip:port (port 0: any free port). Errors name the address and the OS reason.
  static Result<UdpSocket> bind(const std::string& ip, int port);
  UdpSocket(UdpSocket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  UdpSocket& operator=(UdpSocket&& o) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();

  int port() const;  // the bound port
  // Bytes received (>= 0) into `buf`, with the sender in `from`; -1 when nothing is pending.
  // A datagram longer than buf is truncated and reported with its full length (so it is refused).
  long recv(std::span<std::uint8_t> buf, Endpoint& from);
  // True when the whole datagram was handed to the kernel.
  bool send(std::span<const std::uint8_t> bytes, const Endpoint& to);
  // Waits up to timeout_ns for a datagram to be readable; true when one is.
  bool wait_readable(long long timeout_ns);

 private:
  explicit UdpSocket(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace rdip::rig
