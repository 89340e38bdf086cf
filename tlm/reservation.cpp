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

ReservationTimeline::Grant ReservationTimeline::reserve_in_gaps(uint64_t earliest,
                                                                uint64_t cycles) {
  constexpr uint64_t NEVER = std::numeric_limits<uint64_t>::max();
  // First interval that ends after `earliest` (ends are sorted like starts).
  auto first_live = m_intervals.begin() + static_cast<std::ptrdiff_t>(m_head);
  size_t i = static_cast<size_t>(
      std::upper_bound(first_live, m_intervals.end(), earliest,
                       [](uint64_t c, const Interval& iv) { return c < iv.end; }) -
      m_intervals.begin());
  uint64_t cur = earliest;
  uint64_t remaining = cycles;
  uint64_t first = NEVER;
  uint64_t end = earliest;
  while (remaining > 0) {
    if (i < m_intervals.size() && m_intervals[i].start <= cur) {
      cur = m_intervals[i].end; // inside a busy interval: skip it
      ++i;
      continue;
    }
    // Gap [cur, gap_end): take what is needed of it.
    const uint64_t gap_end = i < m_intervals.size() ? m_intervals[i].start : NEVER;
    const uint64_t take = std::min(remaining, gap_end - cur);
    if (first == NEVER)
      first = cur;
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
  m_head = 0;
}

} // namespace vp
