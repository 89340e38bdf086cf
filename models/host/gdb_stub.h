#pragma once
/// GDB remote stub of one hart (the host core): the RSP commands over TCP (tlm/rsp_server.h)
/// on the hart's registers (models/cpu/gdb_target.h) and on memory through the bus's debug
/// path. The core runs it from its own thread: while the debugger holds the hart the stub
/// blocks in stop(), so no simulation time passes. Breakpoints and watchpoints are lists the
/// core's debug loop checks (nothing is written into memory). docs/gdb.md.

#include "models/cpu/hart_state.h"
#include "tlm/config.h"
#include "tlm/rsp_server.h"

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace host {

class GdbStub {
public:
  struct Params {
    uint16_t port = 0; ///< 0: no stub
    bool wait = false; ///< wait for a debugger before the first instruction
    std::string address = "127.0.0.1";
    /// Declares and reads gdb.port, gdb.wait and gdb.address.
    static Params from_config(vp::Config& config);
  };

  /// What the stub reads and writes: the hart and memory (the bus's debug transport).
  class Target {
  public:
    virtual ~Target() = default;
    virtual cpu::HartState& gdb_hart() = 0;
    /// Bytes read at `addr` (fewer at the first unmapped byte).
    virtual uint32_t gdb_read(uint32_t addr, uint8_t* data, uint32_t size) = 0;
    /// Bytes written at `addr` (fewer at the first unmapped byte); keeps decoded code coherent.
    virtual uint32_t gdb_write(uint32_t addr, const uint8_t* data, uint32_t size) = 0;
  };

  /// Threads besides the hart (GDB thread 1) that a debugger may look at, read only, while
  /// the hart is stopped (the platform lists the SIMT warps).
  class Threads {
  public:
    struct Thread {
      uint32_t id;                 ///< GDB thread id: 2 and up, the same for the whole run
      std::string name;            ///< what `info threads` shows (qThreadExtraInfo)
      const cpu::HartState* state; ///< the registers shown
      uint32_t pc;
    };
    virtual ~Threads() = default;
    /// The threads now (asked at every stop).
    virtual std::vector<Thread> list() = 0;
  };

  enum class Resume : uint8_t { CONTINUE, STEP, DETACH, KILL };

  /// Listens on params.address:params.port; throws std::runtime_error naming both when it
  /// cannot. `name` prefixes the log lines.
  GdbStub(std::string name, const Params& params, Target& target);
  ~GdbStub();

  const Params& params() const { return m_params; }
  uint16_t port() const { return m_server->port(); }
  bool connected() const { return m_server->connected(); }
  /// Offers `threads` (not owned; nullptr: none) to the debugger besides the hart.
  void set_threads(Threads* threads) { m_threads = threads; }
  /// gdb.wait: blocks until a debugger connects.
  void wait_for_debugger();

  /// Between instruction blocks: at most every few milliseconds of host time it takes a
  /// debugger that connected or reads what the connected one sent. Returns the signal to stop
  /// with: SIGINT for Ctrl-C, SIGTRAP for a debugger that has just attached; 0 otherwise.
  int poll();
  /// Breakpoints or watchpoints set, or a step asked: the core must check every instruction.
  bool has_points() const { return !m_breakpoints.empty() || !m_watchpoints.empty(); }
  bool breakpoint_at(uint32_t pc) const;
  /// Whether an access of `size` bytes at `addr` hits a watchpoint of its kind; the first hit
  /// is what the next stop reports (watch:, rwatch: or awatch:).
  bool watch_access(uint32_t addr, unsigned size, bool is_write);

  /// Reports a stop with `signal` (plus a breakpoint or watchpoint hit noted since the last
  /// one) and serves the debugger until it resumes, detaches or kills. A debugger that goes
  /// away is a detach (with a warning).
  Resume stop(int signal);
  /// The program exited with `code`: W reply, then the connection is closed.
  void exited(int code);
  /// The run ended with `signal` (fault, limit, the simulation ending under the debugger): X
  /// reply, then the connection is closed.
  void terminated(int signal);

private:
  struct Watchpoint {
    uint32_t addr;
    uint32_t size;
    char type; ///< '2' write, '3' read, '4' access
  };
  /// One packet's reply; sets `resume` for c, s, vCont, D and k.
  std::string handle(const std::string& packet, bool& resumed, Resume& resume);
  static std::string read_registers(const cpu::HartState& hart);
  bool write_registers(const std::string& hex);
  /// The selected thread's registers (a SIMT warp's: a copy with its pc); null for the hart.
  const cpu::HartState* selected_state();
  const Threads::Thread* find_thread(uint64_t id) const;
  std::string thread_info(bool first);
  std::string read_memory(const std::string& args);
  std::string write_memory(const std::string& args, bool binary);
  std::string set_point(const std::string& args, bool insert);
  std::string xfer_features(const std::string& args) const;
  void detached(const char* why);

  std::string m_name;
  Params m_params;
  Target& m_target;
  std::unique_ptr<vp::rsp::Server> m_server;
  std::vector<uint32_t> m_breakpoints; // sorted
  std::vector<Watchpoint> m_watchpoints;
  std::string m_hit;       // "watch:80001234;" for the next stop reply
  std::string m_last_stop; // the last stop reply, for '?'
  bool m_running = false;  // the debugger waits for a stop reply
  bool m_no_ack_next = false;
  Threads* m_threads = nullptr;
  std::vector<Threads::Thread> m_thread_list; // at the current stop
  size_t m_thread_cursor = 0;                 // qfThreadInfo / qsThreadInfo position
  uint64_t m_selected = 1;                    // Hg: the thread g and p read
  cpu::HartState m_view;                      // selected_state()'s copy
  std::chrono::steady_clock::time_point m_next_poll{};
};

} // namespace host
