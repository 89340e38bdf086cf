// The GDB remote serial protocol layer (tlm/rsp_packet.h, tlm/rsp_server.h): checksums,
// escaping of the binary bytes }#$*, framing and parsing, and the TCP endpoint on loopback.
#include "tlm/rsp_packet.h"
#include "tlm/rsp_server.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

namespace {

using vp::rsp::Event;
using vp::rsp::PacketParser;

std::string fmt_hex(uint8_t v) {
  const char* d = "0123456789abcdef";
  return {d[v >> 4], d[v & 15]};
}

Event feed_all(PacketParser& p, const std::string& bytes) {
  Event last = Event::NONE;
  for (char c : bytes) {
    const Event e = p.feed(c);
    if (e != Event::NONE)
      last = e;
  }
  return last;
}

TEST(RspPacket, Checksum) {
  EXPECT_EQ(vp::rsp::checksum(""), 0);
  EXPECT_EQ(vp::rsp::checksum("OK"), 0x9a);
  EXPECT_EQ(vp::rsp::checksum("qSupported"), 0x37);
  EXPECT_EQ(vp::rsp::checksum(std::string(256, '\x01')), 0); // modulo 256
}

TEST(RspPacket, FrameOfPlainPayloads) {
  EXPECT_EQ(vp::rsp::frame("OK"), "$OK#9a");
  EXPECT_EQ(vp::rsp::frame(""), "$#00");
  EXPECT_EQ(vp::rsp::frame("T05thread:1;"), "$T05thread:1;#d7");
}

TEST(RspPacket, EscapesTheFourBinaryBytes) {
  EXPECT_EQ(vp::rsp::escape("a}b#c$d*e"), "a}]b}\x03"
                                          "c}\x04"
                                          "d}\ne");
  const std::string all = std::string("}#$*") + '\0' + "\xff";
  EXPECT_EQ(vp::rsp::unescape(vp::rsp::escape(all)), all);
  EXPECT_EQ(vp::rsp::unescape("}"), std::nullopt); // a lone escape at the end
  // The checksum is over the escaped bytes.
  const std::string f = vp::rsp::frame("l}");
  EXPECT_EQ(f, "$l}]#" + fmt_hex(vp::rsp::checksum("l}]")));
}

TEST(RspPacket, Hex) {
  EXPECT_EQ(vp::rsp::to_hex(std::string("\x00\x7f\xff", 3)), "007fff");
  EXPECT_EQ(vp::rsp::from_hex("007fFF"), std::string("\x00\x7f\xff", 3));
  EXPECT_EQ(vp::rsp::from_hex("0"), std::nullopt);
  EXPECT_EQ(vp::rsp::from_hex("zz"), std::nullopt);
  EXPECT_EQ(vp::rsp::hex_le(0x80000010u, 4), "10000080");
  EXPECT_EQ(vp::rsp::parse_hex_le("10000080", 4), 0x80000010u);
  EXPECT_EQ(vp::rsp::parse_hex_le("100000", 4), std::nullopt);
  EXPECT_EQ(vp::rsp::parse_hex("8000001c"), 0x8000001cu);
  EXPECT_EQ(vp::rsp::parse_hex(""), std::nullopt);
  EXPECT_EQ(vp::rsp::parse_hex("12g"), std::nullopt);
  EXPECT_EQ(vp::rsp::parse_hex("11112222333344445"), std::nullopt);
}

TEST(RspPacket, ParsesPacketsAcksAndInterrupts) {
  PacketParser p;
  EXPECT_EQ(feed_all(p, "$qSupported#37"), Event::PACKET);
  EXPECT_EQ(p.payload(), "qSupported");
  EXPECT_EQ(p.feed('+'), Event::ACK);
  EXPECT_EQ(p.feed('-'), Event::NACK);
  EXPECT_EQ(p.feed('\x03'), Event::INTERRUPT);
  EXPECT_EQ(p.feed('x'), Event::NONE); // noise between packets
  EXPECT_EQ(feed_all(p, "$OK#00"), Event::BAD);
  EXPECT_EQ(feed_all(p, "$OK#9A"), Event::PACKET); // either case of hex digits
  // A cut-off packet is dropped when the next one starts.
  EXPECT_EQ(feed_all(p, "$m8000,4$g#67"), Event::PACKET);
  EXPECT_EQ(p.payload(), "g");
}

TEST(RspPacket, BinaryWriteRoundTrip) {
  // X's data as GDB sends it: every byte, }#$* escaped; the parser gives the raw bytes back.
  std::string data;
  for (int b = 0; b < 256; ++b)
    data += static_cast<char>(b);
  const std::string payload = "X80001000,100:" + data;
  PacketParser p;
  EXPECT_EQ(feed_all(p, vp::rsp::frame(payload)), Event::PACKET);
  EXPECT_EQ(p.payload(), payload);
  // A packet whose escape is broken is refused.
  const std::string broken = "X0,1:}";
  EXPECT_EQ(feed_all(p, "$" + broken + "#" + fmt_hex(vp::rsp::checksum(broken))), Event::BAD);
}

int connect_to(uint16_t port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

std::string read_n(int fd, size_t n) {
  std::string s;
  char c;
  while (s.size() < n && read(fd, &c, 1) == 1)
    s += c;
  return s;
}

TEST(RspServer, ExchangesPacketsWithAcks) {
  vp::rsp::Server server("127.0.0.1", 0);
  ASSERT_NE(server.port(), 0);
  EXPECT_FALSE(server.accept(false)); // nobody yet
  const int fd = connect_to(server.port());
  ASSERT_GE(fd, 0);
  std::string peer;
  ASSERT_TRUE(server.accept(true, &peer));
  EXPECT_EQ(peer.rfind("127.0.0.1:", 0), 0u);
  ASSERT_EQ(write(fd, "+$g#67", 6), 6);
  EXPECT_EQ(server.wait_packet(), "g");
  EXPECT_EQ(read_n(fd, 1), "+");
  ASSERT_EQ(write(fd, "+", 1), 1); // the ack of the reply below
  EXPECT_TRUE(server.send("OK"));
  EXPECT_EQ(read_n(fd, 6), "$OK#9a");
  // While running only Ctrl-C matters.
  EXPECT_FALSE(server.poll_interrupt());
  ASSERT_EQ(write(fd, "\x03", 1), 1);
  for (int i = 0; i < 100 && !server.poll_interrupt(); ++i)
    usleep(10000);
  // The debugger goes away: the next wait says so.
  close(fd);
  EXPECT_EQ(server.wait_packet(), std::nullopt);
  EXPECT_FALSE(server.connected());
}

TEST(RspServer, PortInUseNamesThePort) {
  vp::rsp::Server first("127.0.0.1", 0);
  try {
    vp::rsp::Server second("127.0.0.1", first.port());
    FAIL() << "a second server on one port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("port " + std::to_string(first.port())), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("Address already in use"), std::string::npos) << e.what();
  }
}

TEST(RspServer, BadAddressIsAnError) {
  EXPECT_THROW(vp::rsp::Server("no.such.host.invalid", 0), std::runtime_error);
}

} // namespace
