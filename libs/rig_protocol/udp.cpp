#include "rig_protocol/udp.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace rdip::rig {

std::string to_string(const Endpoint& e) {
  char ip[INET_ADDRSTRLEN] = "?";
  ::inet_ntop(AF_INET, &e.addr.sin_addr, ip, sizeof ip);
  return std::string(ip) + ":" + std::to_string(ntohs(e.addr.sin_port));
}

Result<Endpoint> make_endpoint(const std::string& ip, int port) {
  Endpoint e;
  e.addr.sin_family = AF_INET;
  if (port < 0 || port > 65535)
    return Error{"port " + std::to_string(port) + " out of range 0..65535"};
  e.addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, ip.c_str(), &e.addr.sin_addr) != 1)
    return Error{"address '" + ip + "' is not a dotted IPv4 address"};
  e.valid = true;
  return e;
}

Result<UdpSocket> UdpSocket::bind(const std::string& ip, int port) {
  auto ep = make_endpoint(ip, port);
  if (!ep) return Error{ep.message()};
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error{std::string("socket: ") + std::strerror(errno)};
  UdpSocket s(fd);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&ep->addr), sizeof ep->addr) != 0)
    return Error{"cannot bind " + ip + ":" + std::to_string(port) + ": " + std::strerror(errno)};
  return s;
}

UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

int UdpSocket::port() const {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &n) != 0) return -1;
  return ntohs(a.sin_port);
}

long UdpSocket::recv(std::span<std::uint8_t> buf, Endpoint& from) {
  socklen_t n = sizeof from.addr;
  const ssize_t r = ::recvfrom(fd_, buf.data(), buf.size(), MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&from.addr), &n);
  if (r < 0) return -1;
  from.valid = true;
  return static_cast<long>(r);
}

bool UdpSocket::send(std::span<const std::uint8_t> bytes, const Endpoint& to) {
  if (!to.valid) return false;
  const ssize_t r = ::sendto(fd_, bytes.data(), bytes.size(), 0,
                             reinterpret_cast<const sockaddr*>(&to.addr), sizeof to.addr);
  return r == static_cast<ssize_t>(bytes.size());
}

bool UdpSocket::wait_readable(long long timeout_ns) {
  pollfd p{fd_, POLLIN, 0};
  const int ms = static_cast<int>((timeout_ns + 999'999) / 1'000'000);
  return ::poll(&p, 1, ms) > 0;
}

}  // namespace rdip::rig
