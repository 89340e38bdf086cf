#include "models/host/gdb_stub.h"

#include "models/cpu/gdb_target.h"
#include "tlm/log.h"
#include "tlm/rsp_packet.h"

#include <fmt/format.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace host {

namespace {

/// The largest packet the stub takes (qSupported PacketSize) and the most bytes one m reads.
constexpr size_t PACKET_SIZE = 0x4000;
constexpr uint32_t MAX_READ = (PACKET_SIZE - 16) / 2;
/// Host time between two looks at the socket while the hart runs.
constexpr auto POLL_PERIOD = std::chrono::milliseconds(10);

/// "ADDR,LEN" (hex), with the rest after `stop` (':' or ';') in `rest` when given.
bool parse_addr_len(const std::string& s, uint64_t& addr, uint64_t& len, char stop = '\0',
                    std::string* rest = nullptr) {
  const size_t comma = s.find(',');
  if (comma == std::string::npos)
    return false;
  size_t end = stop ? s.find(stop, comma + 1) : s.size();
  if (end == std::string::npos) {
    if (stop != ';')
      return false;
    end = s.size();
  }
  const auto a = vp::rsp::parse_hex(std::string_view(s).substr(0, comma));
  const auto l = vp::rsp::parse_hex(std::string_view(s).substr(comma + 1, end - comma - 1));
  if (!a || !l || *a > std::numeric_limits<uint32_t>::max())
    return false;
  addr = *a;
  len = *l;
  if (rest)
    *rest = end < s.size() ? s.substr(end + 1) : std::string();
  return true;
}

std::string stop_reply(int signal, const std::string& extra) {
  return fmt::format("T{:02x}thread:1;{}", signal & 0xff, extra);
}

} // namespace

GdbStub::Params GdbStub::Params::from_config(vp::Config& config) {
  Params p;
  p.port = config.get<uint16_t>(
      "gdb.port", p.port,
      "TCP port of the host core's GDB remote stub (docs/gdb.md; 0: no stub); the run stops "
      "while the debugger holds the core");
  p.wait = config.get<bool>("gdb.wait", p.wait,
                            "with gdb.port: wait for a debugger before the first instruction");
  p.address = config.get<std::string>(
      "gdb.address", p.address,
      "address the GDB stub listens on (127.0.0.1: this machine only; 0.0.0.0: every interface)");
  return p;
}

GdbStub::GdbStub(std::string name, const Params& params, Target& target)
    : m_name(std::move(name)), m_params(params), m_target(target) {
  try {
    m_server = std::make_unique<vp::rsp::Server>(params.address, params.port);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("GDB stub (gdb.address, gdb.port): {}", e.what()));
  }
  m_last_stop = stop_reply(SIGTRAP, "");
  fmt::print(stderr, "grugsim: gdb: {} listening on {}:{}{}\n", m_name, m_params.address, port(),
             m_params.wait ? ", waiting for a debugger" : "");
  std::fflush(stderr);
}

GdbStub::~GdbStub() {
  if (connected() && m_running) {
    vp::log_warning(m_name, "gdb: the simulation ended before the program exited; the debugger "
                            "is told it was killed");
    terminated(SIGKILL);
  }
}

void GdbStub::wait_for_debugger() {
  std::string peer;
  if (m_server->accept(true, &peer))
    vp::log_info(m_name, "gdb: debugger connected from {}", peer);
}

int GdbStub::poll() {
  const auto now = std::chrono::steady_clock::now();
  if (now < m_next_poll)
    return 0;
  m_next_poll = now + POLL_PERIOD;
  if (!connected()) {
    std::string peer;
    if (!m_server->accept(false, &peer))
      return 0;
    vp::log_info(m_name, "gdb: debugger connected from {}", peer);
    return SIGTRAP;
  }
  if (m_server->poll_interrupt())
    return SIGINT;
  if (!connected())
    detached("the debugger disconnected unexpectedly");
  return 0;
}

bool GdbStub::breakpoint_at(uint32_t pc) const {
  return std::binary_search(m_breakpoints.begin(), m_breakpoints.end(), pc);
}

bool GdbStub::watch_access(uint32_t addr, unsigned size, bool is_write) {
  for (const Watchpoint& w : m_watchpoints) {
    if (w.type == '2' && !is_write)
      continue;
    if (w.type == '3' && is_write)
      continue;
    if (addr < uint64_t{w.addr} + w.size && w.addr < uint64_t{addr} + size) {
      if (m_hit.empty()) {
        const char* kind = w.type == '2' ? "watch" : w.type == '3' ? "rwatch" : "awatch";
        m_hit = fmt::format("{}:{:x};", kind, std::max(addr, w.addr));
      }
      return true;
    }
  }
  return false;
}

void GdbStub::detached(const char* why) {
  if (why)
    vp::log_warning(m_name, "gdb: {}; the run continues as if detached", why);
  m_server->disconnect();
  m_breakpoints.clear();
  m_watchpoints.clear();
  m_hit.clear();
  m_running = false;
}

GdbStub::Resume GdbStub::stop(int signal) {
  if (!connected())
    return Resume::CONTINUE;
  m_last_stop = stop_reply(signal, m_hit);
  m_hit.clear();
  m_thread_list = m_threads ? m_threads->list() : std::vector<Threads::Thread>();
  m_selected = 1;
  if (m_running && !m_server->send(m_last_stop)) {
    detached("the debugger disconnected unexpectedly");
    return Resume::DETACH;
  }
  m_running = false;
  for (;;) {
    const std::optional<std::string> packet = m_server->wait_packet();
    if (!packet) {
      detached("the debugger disconnected unexpectedly");
      return Resume::DETACH;
    }
    bool resumed = false;
    Resume resume = Resume::CONTINUE;
    const std::string reply = handle(*packet, resumed, resume);
    if (resumed) {
      if (resume == Resume::DETACH) {
        m_server->send(reply);
        detached(nullptr);
        vp::log_info(m_name, "gdb: debugger detached; the run continues");
      } else if (resume == Resume::KILL) {
        m_server->disconnect();
        m_running = false;
      } else {
        m_running = true;
      }
      return resume;
    }
    if (!m_server->send(reply)) {
      detached("the debugger disconnected unexpectedly");
      return Resume::DETACH;
    }
    if (m_no_ack_next)
      m_server->set_no_ack();
    m_no_ack_next = false;
  }
}

void GdbStub::exited(int code) {
  if (connected() && m_running)
    m_server->send(fmt::format("W{:02x}", code & 0xff));
  detached(nullptr);
}

void GdbStub::terminated(int signal) {
  if (connected() && m_running)
    m_server->send(fmt::format("X{:02x}", signal & 0xff));
  detached(nullptr);
}

std::string GdbStub::handle(const std::string& p, bool& resumed, Resume& resume) {
  cpu::HartState& hart = m_target.gdb_hart();
  const auto starts = [&p](const char* prefix) { return p.rfind(prefix, 0) == 0; };
  const auto resume_at = [&](const std::string& addr) {
    if (!addr.empty())
      if (const auto a = vp::rsp::parse_hex(addr))
        hart.pc = static_cast<uint32_t>(*a);
  };
  if (p.empty())
    return "";
  switch (p[0]) {
  case '?':
    return m_last_stop;
  case 'g': {
    const cpu::HartState* view = selected_state();
    return read_registers(view ? *view : hart);
  }
  case 'G':
    if (selected_state())
      return "E01"; // SIMT warps are read only
    return write_registers(p.substr(1)) ? "OK" : "E01";
  case 'p': {
    const cpu::HartState* view = selected_state();
    const auto n = vp::rsp::parse_hex(std::string_view(p).substr(1));
    uint32_t v = 0;
    if (!n || !cpu::gdb::read_register(view ? *view : hart, static_cast<unsigned>(*n), v))
      return "E01";
    return vp::rsp::hex_le(v, 4);
  }
  case 'P': {
    if (selected_state())
      return "E01";
    const size_t eq = p.find('=');
    if (eq == std::string::npos)
      return "E01";
    const auto n = vp::rsp::parse_hex(std::string_view(p).substr(1, eq - 1));
    const auto v = vp::rsp::parse_hex_le(std::string_view(p).substr(eq + 1), 4);
    if (!n || !v || !cpu::gdb::write_register(hart, static_cast<unsigned>(*n), *v))
      return "E01";
    return "OK";
  }
  case 'm':
    return read_memory(p.substr(1));
  case 'M':
    return write_memory(p.substr(1), false);
  case 'X':
    return write_memory(p.substr(1), true);
  case 'Z':
  case 'z':
    return set_point(p.substr(1), p[0] == 'Z');
  case 'c':
    resume_at(p.substr(1));
    resumed = true;
    resume = Resume::CONTINUE;
    return "";
  case 's':
    resume_at(p.substr(1));
    resumed = true;
    resume = Resume::STEP;
    return "";
  case 'C':
  case 'S': { // the signal is dropped: the hart has no signals to deliver
    const size_t semi = p.find(';');
    if (semi != std::string::npos)
      resume_at(p.substr(semi + 1));
    resumed = true;
    resume = p[0] == 'S' ? Resume::STEP : Resume::CONTINUE;
    return "";
  }
  case 'D':
    resumed = true;
    resume = Resume::DETACH;
    return "OK";
  case 'k':
    resumed = true;
    resume = Resume::KILL;
    return "";
  case 'H': {
    // Hg selects the thread that g and p read (0 and -1: any, the hart); Hc is for resuming,
    // which always runs the hart.
    if (p.size() < 2 || p[1] != 'g')
      return "OK";
    const std::string id = p.substr(2);
    if (id == "0" || id == "-1" || id == "1") {
      m_selected = 1;
      return "OK";
    }
    const auto n = vp::rsp::parse_hex(id);
    if (!n || !find_thread(*n))
      return "E01";
    m_selected = *n;
    return "OK";
  }
  case 'T': {
    const auto n = vp::rsp::parse_hex(std::string_view(p).substr(1));
    return n && (*n == 1 || find_thread(*n)) ? "OK" : "E01";
  }
  default:
    break;
  }
  if (starts("qSupported"))
    return fmt::format("PacketSize={:x};qXfer:features:read+;QStartNoAckMode+;vContSupported+",
                       PACKET_SIZE);
  if (starts("qXfer:features:read:"))
    return xfer_features(p.substr(20));
  if (p == "QStartNoAckMode") {
    m_no_ack_next = true; // after this reply's own ack
    return "OK";
  }
  if (p == "qAttached")
    return "1";
  if (p == "qC")
    return "QC1";
  if (p == "qfThreadInfo")
    return thread_info(true);
  if (p == "qsThreadInfo")
    return thread_info(false);
  if (starts("qThreadExtraInfo,")) {
    const auto n = vp::rsp::parse_hex(std::string_view(p).substr(17));
    if (n && *n == 1)
      return vp::rsp::to_hex("host core");
    const Threads::Thread* t = n ? find_thread(*n) : nullptr;
    return t ? vp::rsp::to_hex(t->name) : "E01";
  }
  if (starts("qSymbol"))
    return "OK";
  if (p == "vCont?")
    return "vCont;c;C;s;S";
  if (starts("vCont;")) {
    // The first action decides (one thread): c, C sig, s, S sig, each with an optional :tid.
    const char a = p.size() > 6 ? p[6] : 'c';
    resumed = true;
    resume = a == 's' || a == 'S' ? Resume::STEP : Resume::CONTINUE;
    return "";
  }
  if (p == "vMustReplyEmpty")
    return "";
  return ""; // not supported
}

const GdbStub::Threads::Thread* GdbStub::find_thread(uint64_t id) const {
  for (const Threads::Thread& t : m_thread_list)
    if (t.id == id)
      return &t;
  return nullptr;
}

const cpu::HartState* GdbStub::selected_state() {
  if (m_selected == 1)
    return nullptr;
  const Threads::Thread* t = find_thread(m_selected);
  if (!t) {
    m_selected = 1;
    return nullptr;
  }
  m_view = *t->state;
  m_view.pc = t->pc;
  m_view.csr_ext = nullptr; // a copy: an extension may tell lanes apart by their address
  return &m_view;
}

std::string GdbStub::thread_info(bool first) {
  // The hart, then the other threads, a few hundred ids per packet.
  constexpr size_t PER_PACKET = 256;
  std::string out = "m";
  if (first) {
    m_thread_cursor = 0;
    out += "1";
  }
  if (!first && m_thread_cursor >= m_thread_list.size())
    return "l";
  for (size_t n = 0; n < PER_PACKET && m_thread_cursor < m_thread_list.size(); ++n) {
    if (out.size() > 1)
      out += ',';
    out += fmt::format("{:x}", m_thread_list[m_thread_cursor++].id);
  }
  return out;
}

std::string GdbStub::read_registers(const cpu::HartState& hart) {
  std::string out;
  for (const cpu::gdb::Register& r : cpu::gdb::registers()) {
    uint32_t v = 0;
    cpu::gdb::read_register(hart, r.regnum, v);
    out += vp::rsp::hex_le(v, 4);
  }
  return out;
}

bool GdbStub::write_registers(const std::string& hex) {
  cpu::HartState& hart = m_target.gdb_hart();
  const auto& regs = cpu::gdb::registers();
  if (hex.size() % 8 || hex.size() / 8 > regs.size())
    return false;
  for (size_t i = 0; i < hex.size() / 8; ++i) {
    const auto v = vp::rsp::parse_hex_le(std::string_view(hex).substr(8 * i, 8), 4);
    if (!v)
      return false;
    cpu::gdb::write_register(hart, regs[i].regnum, static_cast<uint32_t>(*v));
  }
  return true;
}

std::string GdbStub::read_memory(const std::string& args) {
  uint64_t addr = 0, len = 0;
  if (!parse_addr_len(args, addr, len))
    return "E01";
  len = std::min<uint64_t>(len, MAX_READ);
  len = std::min<uint64_t>(len, (uint64_t{1} << 32) - addr);
  std::string data(len, '\0');
  const uint32_t got =
      m_target.gdb_read(static_cast<uint32_t>(addr), reinterpret_cast<uint8_t*>(data.data()),
                        static_cast<uint32_t>(len));
  if (got == 0 && len != 0)
    return "E14"; // EFAULT
  data.resize(got);
  return vp::rsp::to_hex(data);
}

std::string GdbStub::write_memory(const std::string& args, bool binary) {
  uint64_t addr = 0, len = 0;
  std::string rest;
  if (!parse_addr_len(args, addr, len, ':', &rest))
    return "E01";
  std::string data;
  if (binary) {
    data = rest; // the packet layer has undone the escapes
  } else {
    const auto bytes = vp::rsp::from_hex(rest);
    if (!bytes)
      return "E01";
    data = *bytes;
  }
  if (data.size() != len || len > (uint64_t{1} << 32) - addr)
    return "E01";
  if (len == 0)
    return "OK"; // GDB's probe for X
  const uint32_t put =
      m_target.gdb_write(static_cast<uint32_t>(addr), reinterpret_cast<const uint8_t*>(data.data()),
                         static_cast<uint32_t>(len));
  return put == len ? "OK" : "E14";
}

std::string GdbStub::set_point(const std::string& args, bool insert) {
  // TYPE,ADDR,KIND: 0 software and 1 hardware breakpoints (the same list), 2 write, 3 read and
  // 4 access watchpoints of KIND bytes.
  if (args.size() < 3 || args[1] != ',' || args[0] < '0' || args[0] > '4')
    return "";
  uint64_t addr = 0, kind = 0;
  if (!parse_addr_len(args.substr(2), addr, kind, ';'))
    return "E01";
  const auto a = static_cast<uint32_t>(addr);
  if (args[0] <= '1') {
    const auto it = std::lower_bound(m_breakpoints.begin(), m_breakpoints.end(), a);
    const bool present = it != m_breakpoints.end() && *it == a;
    if (insert && !present)
      m_breakpoints.insert(it, a);
    else if (!insert && present)
      m_breakpoints.erase(it);
    return "OK";
  }
  if (kind == 0 || kind > 0x10000)
    return "E01";
  const Watchpoint w{a, static_cast<uint32_t>(kind), args[0]};
  const auto same = [&w](const Watchpoint& o) {
    return o.addr == w.addr && o.size == w.size && o.type == w.type;
  };
  if (insert) {
    m_watchpoints.push_back(w);
  } else {
    const auto it = std::find_if(m_watchpoints.begin(), m_watchpoints.end(), same);
    if (it != m_watchpoints.end())
      m_watchpoints.erase(it);
  }
  return "OK";
}

std::string GdbStub::xfer_features(const std::string& args) const {
  // target.xml:OFFSET,LENGTH
  const size_t colon = args.find(':');
  if (colon == std::string::npos || args.substr(0, colon) != "target.xml")
    return "E00";
  uint64_t offset = 0, len = 0;
  if (!parse_addr_len(args.substr(colon + 1), offset, len))
    return "E01";
  const std::string& xml = cpu::gdb::target_xml();
  if (offset >= xml.size())
    return "l";
  len = std::min<uint64_t>(len, PACKET_SIZE - 16);
  const std::string part = xml.substr(offset, len);
  return (offset + part.size() >= xml.size() ? "l" : "m") + part;
}

} // namespace host
