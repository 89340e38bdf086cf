#include "tlm/rsp_server.h"

#include <fmt/format.h>

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace vp::rsp {

Server::Server(const std::string& address, uint16_t port) : m_address(address) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  if (const int rc = getaddrinfo(address.c_str(), service.c_str(), &hints, &found); rc != 0)
    throw std::runtime_error(fmt::format("cannot listen on {} port {}: bad address: {}", address,
                                         port, gai_strerror(rc)));
  int err = 0;
  for (addrinfo* a = found; a && m_listen_fd < 0; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      err = errno;
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, a->ai_addr, a->ai_addrlen) != 0 || ::listen(fd, 1) != 0) {
      err = errno;
      ::close(fd);
      continue;
    }
    m_listen_fd = fd;
  }
  freeaddrinfo(found);
  if (m_listen_fd < 0)
    throw std::runtime_error(
        fmt::format("cannot listen on {} port {}: {}", address, port, std::strerror(err)));
  sockaddr_storage bound{};
  socklen_t len = sizeof bound;
  ::getsockname(m_listen_fd, reinterpret_cast<sockaddr*>(&bound), &len);
  m_port = ntohs(bound.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6&>(bound).sin6_port
                                             : reinterpret_cast<sockaddr_in&>(bound).sin_port);
}

Server::~Server() {
  disconnect();
  if (m_listen_fd >= 0)
    ::close(m_listen_fd);
}

bool Server::accept(bool block, std::string* peer) {
  if (m_fd >= 0)
    return true;
  pollfd p{m_listen_fd, POLLIN, 0};
  int rc;
  do
    rc = ::poll(&p, 1, block ? -1 : 0);
  while (rc < 0 && errno == EINTR);
  if (rc <= 0)
    return false;
  sockaddr_storage from{};
  socklen_t len = sizeof from;
  const int fd = ::accept4(m_listen_fd, reinterpret_cast<sockaddr*>(&from), &len, SOCK_CLOEXEC);
  if (fd < 0)
    return false;
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  m_fd = fd;
  m_no_ack = false;
  m_parser = PacketParser();
  m_pending.clear();
  if (peer) {
    char host[NI_MAXHOST] = "?", serv[NI_MAXSERV] = "?";
    getnameinfo(reinterpret_cast<sockaddr*>(&from), len, host, sizeof host, serv, sizeof serv,
                NI_NUMERICHOST | NI_NUMERICSERV);
    *peer = fmt::format("{}:{}", host, serv);
  }
  return true;
}

void Server::disconnect() {
  if (m_fd >= 0)
    ::close(m_fd);
  m_fd = -1;
}

bool Server::read_some(int timeout_ms) {
  if (m_fd < 0)
    return false;
  pollfd p{m_fd, POLLIN, 0};
  int rc;
  do
    rc = ::poll(&p, 1, timeout_ms);
  while (rc < 0 && errno == EINTR);
  if (rc == 0)
    return true; // nothing yet
  char buf[4096];
  ssize_t n;
  do
    n = ::recv(m_fd, buf, sizeof buf, 0);
  while (n < 0 && errno == EINTR);
  if (n <= 0) {
    disconnect();
    return false;
  }
  m_pending.append(buf, static_cast<size_t>(n));
  return true;
}

bool Server::write_all(const std::string& data) {
  size_t done = 0;
  while (done < data.size() && m_fd >= 0) {
    const ssize_t n = ::send(m_fd, data.data() + done, data.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      disconnect();
      return false;
    }
    done += static_cast<size_t>(n);
  }
  return m_fd >= 0;
}

std::optional<std::string> Server::wait_packet() {
  for (;;) {
    while (!m_pending.empty()) {
      const char c = m_pending.front();
      m_pending.erase(0, 1);
      switch (m_parser.feed(c)) {
      case Event::PACKET:
        if (!m_no_ack && !write_all("+"))
          return std::nullopt;
        return m_parser.payload();
      case Event::BAD:
        if (!m_no_ack && !write_all("-"))
          return std::nullopt;
        break;
      default: // an interrupt while stopped means nothing; acks of earlier sends

        break;
      }
    }
    if (!read_some(-1))
      return std::nullopt;
  }
}

bool Server::poll_interrupt() {
  if (!read_some(0))
    return false;
  // Only the interrupt byte matters while running; a packet's bytes wait for wait_packet().
  if (m_parser.in_packet())
    return false;
  const size_t i = m_pending.find('\x03');
  if (i == std::string::npos)
    return false;
  m_pending.erase(i, 1);
  return true;
}

bool Server::send(const std::string& payload) {
  const std::string framed = frame(payload);
  for (int attempt = 0; attempt < 8; ++attempt) {
    if (!write_all(framed))
      return false;
    if (m_no_ack)
      return true;
    // Wait for the ack; other bytes (an interrupt) are kept for later.
    for (;;) {
      size_t i = 0;
      for (; i < m_pending.size(); ++i)
        if (m_pending[i] == '+' || m_pending[i] == '-')
          break;
      if (i < m_pending.size()) {
        const bool ok = m_pending[i] == '+';
        m_pending.erase(i, 1);
        if (ok)
          return true;
        break; // resend
      }
      if (!read_some(-1))
        return false;
    }
  }
  return true;
}

} // namespace vp::rsp
