#include "tlm/reservation.h"

#include <algorithm>
#include <limits>

namespace vp {

ReservationTimeline::ReservationTimeline(size_t max_intervals)
    : m_max_intervals(std::max<size_t>(max_intervals, 2)) {
  m_intervals.reserve(std::min<size_t>(m_max_intervals + 1, 1024));
}

void ReservationTimeline::clear() {
  m_intervals.clear();
  m_head = 0;
  m_hint = 0;
  m_horizon = 0;
  m_busy = 0;
  m_filled = 0;
  m_clamped = 0;
}

bool ReservationTimeline::busy(uint64_t cycle) const {
  auto first = m_intervals.begin() + static_cast<std::ptrdiff_t>(m_head);
  auto it = std::upper_bound(first, m_intervals.end(), cycle,
                             [](uint64_t c, const Interval& iv) { return c < iv.end; });
  return it != m_intervals.end() && it->start <= cycle;
}

inline size_t ReservationTimeline::first_ending_after(uint64_t cycle) const {
  // Consecutive reservations mostly land in or next to the interval the previous one ended
  // in: try there first, then search the side the answer lies on (ends are sorted).
  const Interval* v = m_intervals.data();
  const size_t n = m_intervals.size();
  const size_t h = m_hint >= m_head && m_hint < n ? m_hint : n - 1;
  auto search = [&](size_t lo, size_t hi) {
    return static_cast<size_t>(
        std::upper_bound(v + lo, v + hi, cycle,
                         [](uint64_t c, const Interval& iv) { return c < iv.end; }) -
        v);
  };
  if (v[h].end > cycle)
    return h == m_head || v[h - 1].end <= cycle ? h : search(m_head, h - 1);
  return v[h + 1].end > cycle ? h + 1 : search(h + 2, n - 1);
}

ReservationTimeline::Grant ReservationTimeline::reserve_in_gaps(uint64_t earliest,
                                                                uint64_t cycles) {
  size_t i = first_ending_after(earliest);
  Interval* v = m_intervals.data();
  // The first free cycle: `earliest`, or the end of the interval holding it (intervals are
  // never adjacent, so that end is free); interval i, if any, starts after it.
  uint64_t cur = earliest;
  if (v[i].start <= cur)
    cur = v[i++].end;
  if (i < m_intervals.size() && cycles < v[i].start - cur) {
    // One piece that stops short of the next interval (the common case).
    const uint64_t end = cur + cycles;
    if (i > m_head && v[i - 1].end == cur) {
      v[i - 1].end = end;
      m_hint = i - 1;
      return {cur, end};
    }
    m_intervals.insert(m_intervals.begin() + static_cast<std::ptrdiff_t>(i), {cur, end});
    m_hint = i;
    if (live_intervals() > m_max_intervals)
      enforce_cap();
    return {cur, end};
  }
  return reserve_pieces(i, cur, cycles);
}

ReservationTimeline::Grant ReservationTimeline::reserve_contiguous(uint64_t earliest,
                                                                   uint64_t cycles) {
  uint64_t start = std::max(earliest, m_horizon);
  if (cycles > 0 && m_head < m_intervals.size() && start < m_intervals.back().end) {
    // From the first interval ending after `start`: skip busy intervals and gaps too short.
    for (size_t i = first_ending_after(start); i < m_intervals.size(); ++i) {
      const Interval& iv = m_intervals[i];
      if (iv.start > start && iv.start - start >= cycles)
        break;
      start = std::max(start, iv.end);
    }
  }
  return reserve(std::max(earliest, start), cycles); // one piece: the gap holds every cycle
}

ReservationTimeline::Grant ReservationTimeline::reserve_pieces(size_t i, uint64_t cur,
                                                               uint64_t cycles) {
  constexpr uint64_t NEVER = std::numeric_limits<uint64_t>::max();
  const uint64_t first = cur;
  uint64_t end = cur;
  for (uint64_t remaining = cycles; remaining > 0;) {
    if (i < m_intervals.size() && m_intervals[i].start <= cur) {
      cur = m_intervals[i].end; // inside a busy interval: skip it
      ++i;
      continue;
    }
    // Gap [cur, gap_end): take what is needed of it.
    const uint64_t gap_end = i < m_intervals.size() ? m_intervals[i].start : NEVER;
    const uint64_t take = std::min(remaining, gap_end - cur);
    end = cur + take;
    remaining -= take;
    const bool left = i > m_head && m_intervals[i - 1].end == cur;
    const bool right = i < m_intervals.size() && end == m_intervals[i].start;
    if (left && right) {
      m_intervals[i - 1].end = m_intervals[i].end;
      m_intervals.erase(m_intervals.begin() + static_cast<std::ptrdiff_t>(i));
      cur = m_intervals[i - 1].end;
    } else if (left) {
      m_intervals[i - 1].end = end;
      cur = end;
    } else if (right) {
      m_intervals[i].start = cur;
      cur = m_intervals[i].end;
      ++i;
    } else {
      m_intervals.insert(m_intervals.begin() + static_cast<std::ptrdiff_t>(i), {cur, end});
      cur = end;
      ++i;
    }
  }
  m_hint = i - 1; // the interval holding the last cycle granted
  if (live_intervals() > m_max_intervals)
    enforce_cap();
  return {first, end};
}

void ReservationTimeline::enforce_cap() {
  // Fill the earliest gap (closest to the horizon, so the least likely to be wanted later).
  while (live_intervals() > m_max_intervals) {
    Interval& a = m_intervals[m_head];
    const Interval& b = m_intervals[m_head + 1];
    m_filled += b.start - a.end;
    a.end = b.end;
    m_intervals.erase(m_intervals.begin() + static_cast<std::ptrdiff_t>(m_head + 1));
  }
}

void ReservationTimeline::compact() {
  m_intervals.erase(m_intervals.begin(), m_intervals.begin() + static_cast<std::ptrdiff_t>(m_head));
  m_hint = m_hint >= m_head ? m_hint - m_head : 0;
  m_head = 0;
}

} // namespace vp
