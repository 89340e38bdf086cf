#pragma once
/// Translation of a warp's sequential runs into x86-64 host code (functional mode): one host
/// function runs a run's instructions lane after lane, with the decoded fields and the lane
/// memory's constants in the code. It gives the interpreter's results and statistics bit for bit
/// (docs/simt.md, "Translated runs"): only the last instruction may store (each lane stages it;
/// LaneMemory::replay_store() writes them after every lane ran), LaneMemory::replay_load() counts
/// the loads' segments after the lanes, and whatever the code does not handle makes the lane give
/// up (the caller puts back the registers each lane saved and interprets the run). Per-operation
/// facts: run_translator_ops.h; the encoder: x86_encoder.h. x86-64 Linux hosts only
/// (RunTranslator::available()); elsewhere runs are interpreted.

#include "models/cpu/decode_cache.h"
#include "models/cpu/hart_state.h"
#include "models/cpu/isa.h"
#include "models/simt/lane_memory.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace simt {

/// The arguments of a translated run (the emitted code reads them at these offsets).
struct RunLanes {
  cpu::HartState* const* state; ///< the lanes' states, in lane order
  const uint32_t* slot;         ///< their thread slots (stack translation)
  uint32_t* save;               ///< [lane][saved register]: what the run overwrites
  uint32_t* segs;               ///< [load][lane] (stride MAX_LANES): each load's segment
  uint8_t* const* pages;        ///< LaneMemory's DMI pages (nullptr: not mapped directly)
  StagedStore* store;           ///< [lane]: the run's last instruction, a store, staged
  uint32_t n;                   ///< lanes
  uint32_t store_refused;       ///< set by the code: some lane's store cannot be staged
};

class RunTranslator {
public:
  static constexpr unsigned MAX_LANES = 32;
  static constexpr unsigned MAX_LOADS = 64; ///< loads per translated run
  static constexpr unsigned MAX_SAVED = 64; ///< registers (x and f) a run may write
  static constexpr unsigned MIN_LENGTH = 4; ///< shorter prefixes stay interpreted
  static constexpr unsigned MAX_BAILS = 64; ///< give-ups (not flag ones) before a run stays
                                            ///< interpreted
  /// 0: every lane ran the run; else 1 + the lane index that gave up (lanes up to it ran).
  using Code = uint32_t (*)(const RunLanes*);

  /// A translated run: the first `count` of the `len` instructions from `pc`.
  struct Run {
    uint32_t pc = 0;
    uint32_t len = 0;
    uint32_t count = 0;     ///< 0: not translated (the run is interpreted)
    uint32_t loads = 0;     ///< loads among the `count` (the table's rows)
    uint32_t saved = 0;     ///< registers each lane saves
    bool host_fp = false;   ///< has host-FPU arithmetic: the host flags are checked after it
    bool uses_fp = false;   ///< has F instructions: needs every live lane with FS Dirty, RNE
    bool last_load = false; ///< its last instruction is a load
    uint8_t store_size = 0; ///< its last instruction is a store of this many bytes (0: none)
    uint32_t bails = 0;
    Code code = nullptr;
    uint16_t save_off[MAX_SAVED] = {}; ///< HartState byte offsets of the saved registers
    uint64_t generation = ~uint64_t{0};
  };

  /// Whether this host can run translated code.
  static bool available();

  /// `memory`'s stack translation, segment size and DMI pages are compiled into the code.
  /// `end_after_sp`: a translation ends after the first word whose rd field is sp (MinSP-PC's
  /// runs do: a write of sp changes the lanes' priority).
  RunTranslator(const LaneMemory& memory, const cpu::DecodeCache& dcache,
                bool end_after_sp = false);
  ~RunTranslator();
  RunTranslator(const RunTranslator&) = delete;
  RunTranslator& operator=(const RunTranslator&) = delete;

  /// The translation of the `len` (>= 1) words at `pc` (`d`: the first one's decoded entry,
  /// the others follow it in its page): translated on first use and after code changed.
  Run& find(uint32_t pc, uint32_t len, const cpu::Decoded* d) {
    const uint64_t gen = m_dcache.code_writes();
    // Two ways per set; a miss replaces the way that was not found last.
    const uint32_t set = (pc * 0x9e3779b1u + len * 0x85ebca77u) >> (32 - SET_BITS);
    Run* const way = &m_runs[size_t{set} * 2];
    for (unsigned i = 0; i < 2; ++i)
      if (__builtin_expect(way[i].pc == pc && way[i].len == len && way[i].generation == gen, 1)) {
        m_last_way[set] = static_cast<uint8_t>(i);
        return way[i];
      }
    const unsigned victim = m_last_way[set] ^ 1u;
    m_last_way[set] = static_cast<uint8_t>(victim);
    translate(way[victim], pc, len, d, gen);
    return way[victim];
  }

  /// The tables a translated run fills (RunLanes::save and ::segs), shared by every warp.
  uint32_t* save_table() { return m_save.data(); }
  uint32_t* segment_table() { return m_segs.data(); }
  StagedStore* store_table() { return m_stores.data(); }

  /// Runs translated so far (a run translated again after a code change counts again).
  uint64_t translated() const { return m_translated; }

private:
  static constexpr unsigned SET_BITS = 12;
  static constexpr size_t RUNS = size_t{2} << SET_BITS;
  static constexpr size_t ARENA_BYTES = size_t{16} << 20;

  void translate(Run& r, uint32_t pc, uint32_t len, const cpu::Decoded* d, uint64_t gen);
  /// Copies `code` into the executable arena; nullptr when it is full.
  Code install(const std::vector<uint8_t>& code);

  const LaneMemory& m_memory;
  const cpu::DecodeCache& m_dcache;
  bool m_end_after_sp;
  std::vector<Run> m_runs;
  std::vector<uint8_t> m_last_way = std::vector<uint8_t>(size_t{1} << SET_BITS);
  std::vector<uint32_t> m_save = std::vector<uint32_t>(size_t{MAX_LANES} * MAX_SAVED);
  std::vector<uint32_t> m_segs = std::vector<uint32_t>(size_t{MAX_LOADS} * MAX_LANES);
  std::vector<StagedStore> m_stores = std::vector<StagedStore>(MAX_LANES);
  uint8_t* m_arena = nullptr; ///< the code, executable view
  uint8_t* m_write = nullptr; ///< the same memory, writable view
  size_t m_used = 0;
  uint64_t m_translated = 0;
};

} // namespace simt
