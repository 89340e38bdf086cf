#include "models/simt/reconvergence_table.h"

#include "firmware/include/simt.h"
#include "models/cpu/isa.h"
#include "models/simt/post_dominators.h"

#include <algorithm>
#include <map>

namespace simt {

namespace {

constexpr uint8_t RA = 1;

bool is_csr_op(cpu::Op op) {
  return op == cpu::Op::CSRRW || op == cpu::Op::CSRRS || op == cpu::Op::CSRRC ||
         op == cpu::Op::CSRRWI || op == cpu::Op::CSRRSI || op == cpu::Op::CSRRCI;
}

bool is_branch(cpu::Op op) {
  return op == cpu::Op::BEQ || op == cpu::Op::BNE || op == cpu::Op::BLT || op == cpu::Op::BGE ||
         op == cpu::Op::BLTU || op == cpu::Op::BGEU;
}

/// Ends a thread or the program: no successor inside the function.
bool is_terminator(const cpu::Decoded& d) {
  return d.op == cpu::Op::ECALL || d.op == cpu::Op::EBREAK || d.op == cpu::Op::MRET ||
         d.op == cpu::Op::ILLEGAL || is_thread_exit(d.raw);
}

} // namespace

bool is_thread_exit(uint32_t word) {
  const cpu::Decoded d = cpu::decode(word);
  return is_csr_op(d.op) && (static_cast<uint32_t>(d.imm) & 0xfff) == SIMT_CSR_EXIT;
}

bool is_return(uint32_t word) {
  const cpu::Decoded d = cpu::decode(word);
  return d.op == cpu::Op::JALR && d.rd == cpu::X_SINK && d.rs1 == RA && d.imm == 0;
}

ReconvergenceTable::ReconvergenceTable(const cpu::ElfImage& elf) {
  // Image words by address, and the executable function ranges.
  std::map<uint32_t, uint32_t> words;
  for (const auto& seg : elf.segments())
    for (size_t off = 0; off + 4 <= seg.data.size(); off += 4) {
      uint32_t w = 0;
      for (unsigned b = 0; b < 4; ++b)
        w |= uint32_t{seg.data[off + b]} << (8 * b);
      words[seg.addr + static_cast<uint32_t>(off)] = w;
    }
  std::vector<const cpu::ElfImage::Symbol*> funcs;
  for (const auto& sym : elf.symbols())
    if (sym.is_function && sym.size >= 4 && (sym.addr & 3) == 0)
      funcs.push_back(&sym);
  std::sort(funcs.begin(), funcs.end(),
            [](const auto* a, const auto* b) { return a->addr < b->addr; });
  // Words outside every function: .rodata, .data (jump tables live there).
  std::vector<uint32_t> data_words;
  auto fit = funcs.begin();
  for (const auto& [addr, w] : words) {
    while (fit != funcs.end() && (*fit)->addr + (*fit)->size <= addr)
      ++fit;
    if (fit == funcs.end() || addr < (*fit)->addr)
      data_words.push_back(w);
  }
  uint32_t last_end = 0;
  for (const auto* f : funcs) {
    if (f->addr < last_end)
      continue; // an alias of (or overlapping) the previous function
    std::vector<uint32_t> code;
    code.reserve(f->size / 4);
    for (uint32_t pc = f->addr; pc + 4 <= f->addr + f->size; pc += 4) {
      const auto it = words.find(pc);
      code.push_back(it == words.end() ? 0u : it->second);
    }
    add_function(f->name, f->addr, code, data_words);
    last_end = f->addr + f->size;
  }
}

void ReconvergenceTable::add_function(const std::string& name, uint32_t addr,
                                      const std::vector<uint32_t>& words,
                                      const std::vector<uint32_t>& data_words) {
  const auto n = static_cast<uint32_t>(words.size());
  const uint32_t end = addr + 4 * n;
  const auto inside = [&](uint32_t target) {
    return target >= addr && target < end && (target & 3) == 0;
  };
  std::vector<cpu::Decoded> dec(n);
  for (uint32_t i = 0; i < n; ++i)
    dec[i] = cpu::decode(words[i]);

  // Jump-table candidates: data words pointing at an instruction of this function.
  std::vector<uint32_t> table_targets;
  for (uint32_t w : data_words)
    if (inside(w))
      table_targets.push_back(w);
  std::sort(table_targets.begin(), table_targets.end());
  table_targets.erase(std::unique(table_targets.begin(), table_targets.end()), table_targets.end());

  // 1. Leaders.
  std::vector<uint8_t> leader(n + 1, 0);
  leader[0] = 1;
  leader[n] = 1;
  bool has_indirect = false;
  for (uint32_t i = 0; i < n; ++i) {
    const cpu::Decoded& d = dec[i];
    const uint32_t pc = addr + 4 * i;
    const bool jal = d.op == cpu::Op::JAL;
    const bool jalr = d.op == cpu::Op::JALR;
    if (is_branch(d.op) || (jal && d.rd == cpu::X_SINK)) {
      const uint32_t t = pc + static_cast<uint32_t>(d.imm);
      if (inside(t))
        leader[(t - addr) / 4] = 1;
    }
    if (jalr && d.rd == cpu::X_SINK && !is_return(d.raw))
      has_indirect = true;
    if (is_branch(d.op) || (jal && d.rd == cpu::X_SINK) || (jalr && d.rd == cpu::X_SINK) ||
        is_terminator(d))
      leader[i + 1] = 1;
  }
  if (has_indirect)
    for (uint32_t t : table_targets)
      leader[(t - addr) / 4] = 1;

  // 2. Blocks and the block of every instruction.
  std::vector<uint32_t> block_of(n + 1, 0);
  std::vector<uint32_t> starts;
  for (uint32_t i = 0; i < n; ++i) {
    if (leader[i])
      starts.push_back(i);
    block_of[i] = static_cast<uint32_t>(starts.size() - 1);
  }
  const auto nb = static_cast<uint32_t>(starts.size());
  // Tail calls (`j` out of the function) go to one virtual node per callee, then to the exit:
  // paths that tail-call the same function reconverge at its entry (same call depth).
  std::vector<uint32_t> tail_targets;
  for (uint32_t b = 0; b < nb; ++b) {
    const uint32_t last = (b + 1 < nb ? starts[b + 1] : n) - 1;
    const cpu::Decoded& d = dec[last];
    const uint32_t t = addr + 4 * last + static_cast<uint32_t>(d.imm);
    if (d.op == cpu::Op::JAL && d.rd == cpu::X_SINK && !inside(t))
      tail_targets.push_back(t);
  }
  std::sort(tail_targets.begin(), tail_targets.end());
  tail_targets.erase(std::unique(tail_targets.begin(), tail_targets.end()), tail_targets.end());
  const auto nt = static_cast<uint32_t>(tail_targets.size());
  const uint32_t exit = nb + nt;
  block_of[n] = exit; // falling off the end leaves the function

  // 3. Successors from each block's last instruction.
  Function info{name, addr, 4 * n, nb, 0, 0};
  std::vector<std::vector<uint32_t>> succ(nb + nt, std::vector<uint32_t>{});
  for (uint32_t k = 0; k < nt; ++k)
    succ[nb + k].push_back(exit);
  for (uint32_t b = 0; b < nb; ++b) {
    const uint32_t last = (b + 1 < nb ? starts[b + 1] : n) - 1;
    const cpu::Decoded& d = dec[last];
    const uint32_t pc = addr + 4 * last;
    auto& s = succ[b];
    const auto to = [&](uint32_t target) {
      s.push_back(inside(target) ? block_of[(target - addr) / 4] : exit);
    };
    if (is_branch(d.op)) {
      to(pc + static_cast<uint32_t>(d.imm));
      s.push_back(block_of[last + 1]);
    } else if (d.op == cpu::Op::JAL && d.rd == cpu::X_SINK) {
      const uint32_t t = pc + static_cast<uint32_t>(d.imm);
      if (inside(t))
        to(t);
      else
        s.push_back(nb + static_cast<uint32_t>(
                             std::lower_bound(tail_targets.begin(), tail_targets.end(), t) -
                             tail_targets.begin()));
    } else if (d.op == cpu::Op::JALR && d.rd == cpu::X_SINK) {
      if (is_return(d.raw)) {
        s.push_back(exit);
      } else if (!table_targets.empty()) {
        for (uint32_t t : table_targets)
          to(t);
        ++info.jump_tables;
      } else {
        s.push_back(exit);
        ++info.unresolved;
      }
    } else if (is_terminator(d)) {
      s.push_back(exit);
    } else {
      s.push_back(block_of[last + 1]); // calls return here; plain fall-through
    }
    std::sort(s.begin(), s.end());
    s.erase(std::unique(s.begin(), s.end()), s.end());
  }

  // 4. The immediate post-dominator of each block is the reconvergence point of its exit.
  const std::vector<uint32_t> ipdom = immediate_post_dominators(succ);
  std::vector<uint32_t> block_pcs(nb);
  for (uint32_t b = 0; b < nb; ++b)
    block_pcs[b] = addr + 4 * starts[b];
  for (uint32_t b = 0; b < nb; ++b) {
    const uint32_t last = (b + 1 < nb ? starts[b + 1] : n) - 1;
    const uint32_t p = ipdom[b];
    uint32_t rpc = RPC_RETURN;
    if (p < nb)
      rpc = block_pcs[p];
    else if (p < exit)
      rpc = tail_targets[p - nb]; // the tail-called function's entry
    m_rpc[addr + 4 * last] = rpc;
  }

  // Keep functions sorted by address.
  const auto pos = std::upper_bound(m_functions.begin(), m_functions.end(), addr,
                                    [](uint32_t a, const Function& f) { return a < f.addr; });
  const auto idx = pos - m_functions.begin();
  m_functions.insert(pos, info);
  m_blocks.insert(m_blocks.begin() + idx, block_pcs);
}

int ReconvergenceTable::function_index(uint32_t pc) const {
  const auto pos = std::upper_bound(m_functions.begin(), m_functions.end(), pc,
                                    [](uint32_t a, const Function& f) { return a < f.addr; });
  if (pos == m_functions.begin())
    return -1;
  const auto& f = *(pos - 1);
  return pc - f.addr < f.size ? static_cast<int>(pos - 1 - m_functions.begin()) : -1;
}

} // namespace simt
