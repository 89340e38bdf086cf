#pragma once
/// The GDB remote serial protocol's packet layer (no sockets, no target knowledge): framing
/// `$payload#cs` with the modulo-256 checksum, the escaping of the binary bytes `}#$*`
/// (`}` then the byte XOR 0x20), hex helpers, and an incremental parser of the bytes a
/// debugger sends (packets, acks, and the interrupt byte 0x03). Run-length encoding is never
/// sent, and not decoded: GDB sends it only in replies, never to a stub.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace vp::rsp {

/// The modulo-256 sum of `data`'s bytes.
uint8_t checksum(std::string_view data);
/// `data` with each of `}`, `#`, `$` and `*` sent as `}` and the byte XOR 0x20.
std::string escape(std::string_view data);
/// The inverse of escape(); nullopt when `data` ends in a lone `}`.
std::optional<std::string> unescape(std::string_view data);
/// `$` escape(payload) `#` two lowercase hex digits of the escaped text's checksum.
std::string frame(std::string_view payload);

/// Lowercase hex of each byte of `data`.
std::string to_hex(std::string_view data);
/// The bytes of an even-length hex string; nullopt on any other character or an odd length.
std::optional<std::string> from_hex(std::string_view hex);
/// `value`'s `bytes` bytes, least significant first, as hex (a register in target order).
std::string hex_le(uint64_t value, unsigned bytes);
/// The little-endian hex of hex_le(); nullopt unless exactly 2 * `bytes` hex digits.
std::optional<uint64_t> parse_hex_le(std::string_view hex, unsigned bytes);
/// A big-endian hex number as GDB writes addresses and lengths ("8000001c"); nullopt on an
/// empty string, a non-hex character or more than 16 digits.
std::optional<uint64_t> parse_hex(std::string_view hex);

/// What PacketParser::feed() recognised.
enum class Event : uint8_t {
  NONE,      ///< byte consumed, nothing complete yet
  PACKET,    ///< a packet with a good checksum: payload() holds it, unescaped (ack it)
  BAD,       ///< a packet with a bad checksum or a broken escape (nack it)
  INTERRUPT, ///< the out-of-band byte 0x03 (Ctrl-C) outside a packet
  ACK,       ///< `+`
  NACK,      ///< `-`
};

/// Parses the byte stream from a debugger, one byte at a time. Bytes outside a packet other
/// than `+`, `-` and 0x03 are ignored (as GDB does).
class PacketParser {
public:
  Event feed(char c);
  /// The last PACKET's payload, unescaped.
  const std::string& payload() const { return m_payload; }
  /// True between `$` and the second checksum digit.
  bool in_packet() const { return m_state != State::IDLE; }

private:
  enum class State : uint8_t { IDLE, DATA, SUM1, SUM2 };
  State m_state = State::IDLE;
  std::string m_raw; // between $ and #, as received
  char m_sum_hi = 0;
  std::string m_payload;
};

} // namespace vp::rsp
