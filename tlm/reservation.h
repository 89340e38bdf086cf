#pragma once
/// Busy-interval timeline of one shared resource (a bus, a memory module), in whole cycles.
///
/// A reservation takes the first `cycles` free cycles at or after its earliest start, split
/// across gaps when needed (the resource interleaves beats of different requests). Because
/// free cycles are found in the whole timeline rather than after a single "next free" time,
/// a request with an early timestamp that arrives late (temporal decoupling) still finds the
/// gap it would have found, and the set of busy cycles does not depend on arrival order (the
/// linear-probing argument). Versus strict time order, one request's completion moves by at
/// most the work other initiators put on this resource within one quantum of it, at most
/// (N - 1) * (Q + n_max) cycles. Proof, closed-loop figures and memory bound: docs/timing.md.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace vp {

class ReservationTimeline {
public:
  /// Cycles [first, end) bound the cycles given to one reservation (end - first >= cycles).
  struct Grant {
    uint64_t first;
    uint64_t end;
  };

  /// `max_intervals` caps the live busy intervals; beyond it the earliest gap is filled.
  explicit ReservationTimeline(size_t max_intervals = 4096);

  /// Occupies the first `cycles` free cycles at or after `earliest` (clamped to the horizon).
  /// cycles == 0 returns {earliest, earliest} and reserves nothing.
  Grant reserve(uint64_t earliest, uint64_t cycles) {
    if (earliest < m_horizon) {
      earliest = m_horizon;
      ++m_clamped;
    }
    if (cycles == 0)
      return {earliest, earliest};
    m_busy += cycles;
    // Fast paths: at or after the start of the last busy interval, the first free cycle is
    // max(earliest, its end) and every later one is free (in-order arrivals; a saturated
    // resource, where early requests land in the one long busy interval).
    if (m_head == m_intervals.size() || earliest > m_intervals.back().end) {
      m_intervals.push_back({earliest, earliest + cycles});
      if (live_intervals() > m_max_intervals)
        enforce_cap();
      return {earliest, earliest + cycles};
    }
    Interval& last = m_intervals.back();
    if (earliest >= last.start) {
      const uint64_t first = last.end;
      last.end += cycles;
      return {first, last.end};
    }
    // Out of order, the common case: `earliest` in or just after the interval the previous
    // such reservation ended in, and the gap after it holds all cycles.
    Interval* v = m_intervals.data();
    const size_t h = m_hint;
    if (h >= m_head && h + 1 < m_intervals.size() && earliest >= v[h].start &&
        earliest <= v[h].end && cycles < v[h + 1].start - v[h].end) {
      const uint64_t first = v[h].end;
      v[h].end += cycles;
      return {first, v[h].end};
    }
    return reserve_in_gaps(earliest, cycles);
  }

  /// Occupies `cycles` consecutive free cycles, the first such run at or after `earliest`
  /// (an operation that cannot be split, such as a DRAM row activation).
  Grant reserve_contiguous(uint64_t earliest, uint64_t cycles);

  /// Forgets intervals that end at or before `horizon`; a later reserve() starting before the
  /// horizon is clamped to it (and counted in clamped()).
  void prune(uint64_t horizon) {
    if (horizon <= m_horizon)
      return;
    m_horizon = horizon;
    while (m_head < m_intervals.size() && m_intervals[m_head].end <= horizon)
      ++m_head;
    if (m_head >= 64 && 2 * m_head >= m_intervals.size())
      compact();
  }

  /// Forgets everything (busy intervals, horizon, totals).
  void clear();

  /// Cycles reserved so far (the sum of `cycles` over all reserve() calls).
  uint64_t busy_cycles() const { return m_busy; }
  /// Free cycles that were filled because the interval cap was reached (pessimism added).
  uint64_t filled_cycles() const { return m_filled; }
  /// Reservations whose earliest start lay before the pruning horizon.
  uint64_t clamped() const { return m_clamped; }
  /// Busy intervals currently kept.
  size_t live_intervals() const { return m_intervals.size() - m_head; }
  /// One past the last busy cycle (0 when nothing is kept).
  uint64_t last_end() const { return m_head == m_intervals.size() ? 0 : m_intervals.back().end; }
  /// Is `cycle` busy (within the kept intervals)?
  bool busy(uint64_t cycle) const;

private:
  struct Interval {
    uint64_t start;
    uint64_t end;
  };

  /// reserve() before the last busy interval.
  Grant reserve_in_gaps(uint64_t earliest, uint64_t cycles);
  /// The general case: free cycles from `cur` (free) on, interval i the next busy one.
  Grant reserve_pieces(size_t i, uint64_t cur, uint64_t cycles);
  /// Index of the first live interval ending after `cycle`; one must exist.
  size_t first_ending_after(uint64_t cycle) const;
  void enforce_cap();
  void compact();

  std::vector<Interval> m_intervals; // sorted, disjoint, never adjacent; live from m_head
  size_t m_head = 0;
  size_t m_hint = 0; // the interval the last out-of-order reservation ended in: look there first
  size_t m_max_intervals;
  uint64_t m_horizon = 0;
  uint64_t m_busy = 0;
  uint64_t m_filled = 0;
  uint64_t m_clamped = 0;
};

} // namespace vp
