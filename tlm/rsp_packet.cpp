#include "tlm/rsp_packet.h"

namespace vp::rsp {

namespace {

constexpr char HEX[] = "0123456789abcdef";

int hex_digit(char c) {
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  if (c >= 'A' && c <= 'F')
    return c - 'A' + 10;
  return -1;
}

bool needs_escape(char c) {
  return c == '}' || c == '#' || c == '$' || c == '*';
}

} // namespace

uint8_t checksum(std::string_view data) {
  uint8_t sum = 0;
  for (char c : data)
    sum = static_cast<uint8_t>(sum + static_cast<uint8_t>(c));
  return sum;
}

std::string escape(std::string_view data) {
  std::string out;
  out.reserve(data.size());
  for (char c : data) {
    if (needs_escape(c)) {
      out += '}';
      out += static_cast<char>(c ^ 0x20);
    } else {
      out += c;
    }
  }
  return out;
}

std::optional<std::string> unescape(std::string_view data) {
  std::string out;
  out.reserve(data.size());
  for (size_t i = 0; i < data.size(); ++i) {
    if (data[i] != '}') {
      out += data[i];
      continue;
    }
    if (++i == data.size())
      return std::nullopt;
    out += static_cast<char>(data[i] ^ 0x20);
  }
  return out;
}

std::string frame(std::string_view payload) {
  const std::string body = escape(payload);
  const uint8_t sum = checksum(body);
  std::string out;
  out.reserve(body.size() + 4);
  out += '$';
  out += body;
  out += '#';
  out += HEX[sum >> 4];
  out += HEX[sum & 15];
  return out;
}

std::string to_hex(std::string_view data) {
  std::string out;
  out.reserve(2 * data.size());
  for (char c : data) {
    const auto b = static_cast<uint8_t>(c);
    out += HEX[b >> 4];
    out += HEX[b & 15];
  }
  return out;
}

std::optional<std::string> from_hex(std::string_view hex) {
  if (hex.size() % 2)
    return std::nullopt;
  std::string out;
  out.reserve(hex.size() / 2);
  for (size_t i = 0; i < hex.size(); i += 2) {
    const int hi = hex_digit(hex[i]), lo = hex_digit(hex[i + 1]);
    if (hi < 0 || lo < 0)
      return std::nullopt;
    out += static_cast<char>(hi << 4 | lo);
  }
  return out;
}

std::string hex_le(uint64_t value, unsigned bytes) {
  std::string out;
  out.reserve(2 * bytes);
  for (unsigned i = 0; i < bytes; ++i) {
    const auto b = static_cast<uint8_t>(value >> (8 * i));
    out += HEX[b >> 4];
    out += HEX[b & 15];
  }
  return out;
}

std::optional<uint64_t> parse_hex_le(std::string_view hex, unsigned bytes) {
  if (bytes > 8 || hex.size() != 2 * size_t{bytes})
    return std::nullopt;
  const std::optional<std::string> raw = from_hex(hex);
  if (!raw)
    return std::nullopt;
  uint64_t v = 0;
  for (unsigned i = 0; i < bytes; ++i)
    v |= uint64_t{static_cast<uint8_t>((*raw)[i])} << (8 * i);
  return v;
}

std::optional<uint64_t> parse_hex(std::string_view hex) {
  if (hex.empty() || hex.size() > 16)
    return std::nullopt;
  uint64_t v = 0;
  for (char c : hex) {
    const int d = hex_digit(c);
    if (d < 0)
      return std::nullopt;
    v = v << 4 | static_cast<uint64_t>(d);
  }
  return v;
}

Event PacketParser::feed(char c) {
  switch (m_state) {
  case State::IDLE:
    if (c == '$') {
      m_raw.clear();
      m_state = State::DATA;
    } else if (c == '\x03') {
      return Event::INTERRUPT;
    } else if (c == '+') {
      return Event::ACK;
    } else if (c == '-') {
      return Event::NACK;
    }
    return Event::NONE;
  case State::DATA:
    if (c == '#')
      m_state = State::SUM1;
    else if (c == '$') // a new packet restarts (the previous one was cut off)
      m_raw.clear();
    else
      m_raw += c;
    return Event::NONE;
  case State::SUM1:
    m_sum_hi = c;
    m_state = State::SUM2;
    return Event::NONE;
  case State::SUM2: {
    m_state = State::IDLE;
    const int hi = hex_digit(m_sum_hi), lo = hex_digit(c);
    if (hi < 0 || lo < 0 || checksum(m_raw) != (hi << 4 | lo))
      return Event::BAD;
    std::optional<std::string> p = unescape(m_raw);
    if (!p)
      return Event::BAD;
    m_payload = std::move(*p);
    return Event::PACKET;
  }
  }
  return Event::NONE;
}

} // namespace vp::rsp
