#pragma once
/// A TCP endpoint of the GDB remote serial protocol for one debugger at a time: listens on an
/// address and port, accepts a connection (blocking, or polled), and exchanges packets
/// (tlm/rsp_packet.h) with acknowledgements until the debugger asks for QStartNoAckMode.
/// Single-threaded: the caller polls it between instruction blocks.

#include "tlm/rsp_packet.h"

#include <cstdint>
#include <optional>
#include <string>

namespace vp::rsp {

class Server {
public:
  /// Listens on `address` (numeric or a host name; 127.0.0.1 keeps it local) and `port` (0:
  /// the system picks a free one, see port()). Throws std::runtime_error naming the address
  /// and port when it cannot (bad address, port in use, no permission).
  Server(const std::string& address, uint16_t port);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// The port listened on (the chosen one when constructed with 0).
  uint16_t port() const { return m_port; }
  const std::string& address() const { return m_address; }

  /// Waits for a debugger (block) or takes one that is already waiting (poll); true when one
  /// is connected afterwards. `peer` gets its address.
  bool accept(bool block, std::string* peer = nullptr);
  bool connected() const { return m_fd >= 0; }
  /// Closes the connection (the listener stays open for the next debugger).
  void disconnect();

  /// Blocks until the next packet; nullopt when the debugger went away (connection closed).
  /// An interrupt byte meanwhile is dropped (the target is stopped already).
  std::optional<std::string> wait_packet();
  /// Reads what has arrived without blocking; true when it held the interrupt byte 0x03. Sets
  /// connected() false when the debugger went away.
  bool poll_interrupt();
  /// Sends one packet (framed and escaped) and, in ack mode, waits for its `+` (resending on
  /// `-`). False when the connection is gone.
  bool send(const std::string& payload);
  /// After the debugger's QStartNoAckMode has been answered: no more acks either way.
  void set_no_ack() { m_no_ack = true; }

private:
  /// Reads into m_buffer; timeout_ms < 0 blocks. False on end of file or error (disconnects).
  bool read_some(int timeout_ms);
  bool write_all(const std::string& data);

  int m_listen_fd = -1;
  int m_fd = -1;
  uint16_t m_port = 0;
  std::string m_address;
  bool m_no_ack = false;
  PacketParser m_parser;
  std::string m_pending; // received bytes not yet fed to the parser
};

} // namespace vp::rsp
