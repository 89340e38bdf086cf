#pragma once
/// Reconvergence points of a kernel image with no compiler help: every function symbol of
/// the ELF is split into basic blocks, its control-flow graph built (calls fall through to
/// their return point, `ret` leaves the function, tail calls (`j` out of it) meet at the
/// callee's entry, indirect jumps go to the
/// jump-table targets found in the image's data words or else leave the function), and each
/// block's immediate post-dominator is the reconvergence pc of the branch or jump ending it.

#include "models/cpu/elf_image.h"
#include "models/cpu/isa.h"

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace simt {

/// Reconvergence at the function's exit: lanes wait at the function's return (`ret`) at the
/// same call depth.
constexpr uint32_t RPC_RETURN = 0xffffffffu;

class ReconvergenceTable {
public:
  struct Function {
    std::string name;
    uint32_t addr;
    uint32_t size;
    uint32_t blocks;
    uint32_t jump_tables; ///< indirect jumps resolved through jump-table targets
    uint32_t unresolved;  ///< indirect jumps without known targets (reconverge at exit)
  };

  ReconvergenceTable() = default;
  /// Analyses every function symbol (with a size) in an executable segment of `elf`.
  explicit ReconvergenceTable(const cpu::ElfImage& elf);
  /// Analyses one function of `size` bytes at `addr` given its instruction words;
  /// `data_words` are the words outside any function (jump-table candidates).
  void add_function(const std::string& name, uint32_t addr, const std::vector<uint32_t>& words,
                    const std::vector<uint32_t>& data_words);

  /// Reconvergence pc for a divergent branch/jump at `pc`: a block start, RPC_RETURN (the
  /// function exit), or RPC_RETURN for pcs the analysis does not cover.
  uint32_t reconvergence_pc(uint32_t pc) const {
    const auto it = m_rpc.find(pc);
    return it == m_rpc.end() ? RPC_RETURN : it->second;
  }
  bool covers(uint32_t pc) const { return m_rpc.count(pc) != 0; }
  /// Index into functions() of the function holding `pc`, or -1.
  int function_index(uint32_t pc) const;
  const std::vector<Function>& functions() const { return m_functions; }
  /// Block start pcs of function `index` (sorted), for tests and tools.
  const std::vector<uint32_t>& block_starts(size_t index) const { return m_blocks[index]; }

private:
  std::unordered_map<uint32_t, uint32_t> m_rpc; // pc of a block's last instruction -> rpc
  std::vector<Function> m_functions;            // sorted by address after construction
  std::vector<std::vector<uint32_t>> m_blocks;
};

/// Whether the decoded word is a thread exit (a write of the SIMT exit CSR).
bool is_thread_exit(uint32_t word);
/// `jalr x0, 0(ra)`: a function return.
bool is_return(uint32_t word);
inline bool is_return(const cpu::Decoded& d) {
  return d.op == cpu::Op::JALR && d.rd == cpu::X_SINK && d.rs1 == 1 && d.imm == 0;
}

} // namespace simt
