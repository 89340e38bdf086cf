#pragma once
/// Simulation statistics: counters, scalars, histograms and formulas, each with a name, a unit
/// and a description, collected in a hierarchy of StatGroups and dumped as one flat JSON object
/// keyed by full dotted path ("memory.module0.bytes_read"). Format: docs/stats.md.
/// Hot loops count in a local variable and add() once; every stat has a stable address.

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace vp {

/// A bad stat declaration (duplicate or malformed name, bad histogram shape, failing formula).
class StatError : public std::runtime_error {
public:
  using runtime_error::runtime_error;
};

/// Common part of every statistic: identity, reset and JSON form.
class Stat {
public:
  Stat(std::string name, std::string unit, std::string desc);
  virtual ~Stat() = default;
  Stat(const Stat&) = delete;
  Stat& operator=(const Stat&) = delete;

  const std::string& name() const { return m_name; }
  /// Full dotted path once added to a StatGroup, else the name.
  const std::string& path() const { return m_path; }
  const std::string& unit() const { return m_unit; }
  const std::string& desc() const { return m_desc; }
  /// "counter", "scalar", "histogram", "formula", "series", "breakdown" or "text" (the "type"
  /// field of the JSON entry).
  virtual const char* type() const = 0;
  /// Back to the state right after construction (formulas: nothing to do).
  virtual void reset() = 0;
  /// The JSON entry {"type", "value" (or histogram fields), "unit", "desc"}.
  virtual nlohmann::json to_json() const = 0;
  /// The value column of the text summary, e.g. "123" or "n=10 mean=2.5 min=1 max=4".
  virtual std::string value_text() const = 0;

private:
  friend class StatGroup;
  std::string m_name;
  std::string m_path;
  std::string m_unit;
  std::string m_desc;
};

/// An event count.
class Counter final : public Stat {
public:
  using Stat::Stat;
  void add(uint64_t n = 1) { m_value += n; }
  Counter& operator+=(uint64_t n) {
    m_value += n;
    return *this;
  }
  Counter& operator++() {
    ++m_value;
    return *this;
  }
  uint64_t value() const { return m_value; }

  const char* type() const override { return "counter"; }
  void reset() override { m_value = 0; }
  nlohmann::json to_json() const override;
  std::string value_text() const override;

private:
  uint64_t m_value = 0;
};

/// A measured value (last one set wins); non-finite values dump as null.
class Scalar final : public Stat {
public:
  using Stat::Stat;
  void set(double v) { m_value = v; }
  double value() const { return m_value; }

  const char* type() const override { return "scalar"; }
  void reset() override { m_value = 0.0; }
  nlohmann::json to_json() const override;
  std::string value_text() const override;

private:
  double m_value = 0.0;
};

/// Fixed-width buckets: bucket i counts samples in [lower + i*width, lower + (i+1)*width);
/// samples below `lower` count as underflow, at or above the last edge as overflow. Or log2
/// buckets, for quantities that span decades (latencies): bucket 0 counts samples in [0, 1),
/// bucket i >= 1 those in [2^(i-1), 2^i); negative samples count as underflow, samples at or
/// above 2^(buckets-1) as overflow. Or auto-width buckets (a linear histogram from 0 whose
/// bucket width starts at 1 and doubles, merging neighbouring buckets, until the largest sample
/// fits: the distribution is kept at every scale, never lost to overflow). count, sum, min, max
/// and mean cover every sample except NaN, which only counts in nan_count().
class Histogram final : public Stat {
public:
  /// The shape of a log2 histogram: its number of buckets (1 to MAX_LOG2_BUCKETS).
  struct Log2Buckets {
    size_t buckets;
  };
  static constexpr size_t MAX_LOG2_BUCKETS = 1025; // up to 2^1024, above every finite double
  /// The shape of an auto-width histogram: an even number of buckets (2 or more).
  struct AutoWidth {
    size_t buckets;
  };
  /// An auto-width histogram's widest bucket; samples beyond buckets x this overflow.
  static constexpr double MAX_AUTO_WIDTH = 4503599627370496.0; // 2^52

  /// Throws StatError naming `who` unless width > 0 and finite, buckets >= 1 and lower is finite.
  static void check_shape(const std::string& who, double bucket_width, size_t buckets,
                          double lower);
  /// Throws StatError naming `who` unless 1 <= shape.buckets <= MAX_LOG2_BUCKETS.
  static void check_shape(const std::string& who, Log2Buckets shape);
  /// Throws StatError naming `who` unless shape.buckets is even and at least 2.
  static void check_shape(const std::string& who, AutoWidth shape);
  /// Throws as check_shape() does, naming the histogram.
  Histogram(std::string name, std::string unit, std::string desc, double bucket_width,
            size_t buckets, double lower = 0.0);
  /// A log2 histogram; throws as check_shape() does, naming it.
  Histogram(std::string name, std::string unit, std::string desc, Log2Buckets shape);
  /// An auto-width histogram; throws as check_shape() does, naming it.
  Histogram(std::string name, std::string unit, std::string desc, AutoWidth shape);

  void sample(double v, uint64_t count = 1);
  /// sample(double(v)) without floating-point division (a hot path: cycle counts); the
  /// same buckets, sum, min and max. (A log2 histogram takes sample_log2(), out of this path.)
  [[gnu::always_inline]] void sample_integer(uint64_t v) {
    if (v >= m_integer_limit) {
      if (m_log2)
        sample_log2(v);
      else
        sample(static_cast<double>(v));
      return;
    }
    const double d = static_cast<double>(v);
    m_min = std::min(m_min, d);
    m_max = std::max(m_max, d);
    ++m_count;
    m_sum += d;
    if (v < m_lower_integer) {
      ++m_underflow;
      return;
    }
    const uint64_t bucket = (v - m_lower_integer) >> m_width_shift;
    if (__builtin_expect(bucket >= m_buckets.size(), 0))
      sample_past_the_end(v);
    else
      ++m_buckets[bucket];
  }
  /// Samples taken, NaN excluded (= sum of buckets + underflow + overflow).
  uint64_t count() const { return m_count; }
  double sum() const { return m_sum; }
  /// 0 when count() == 0.
  double mean() const { return m_count ? m_sum / static_cast<double>(m_count) : 0.0; }
  /// Smallest and largest finite sample; 0 when count() == 0.
  double min() const { return m_count ? m_min : 0.0; }
  double max() const { return m_count ? m_max : 0.0; }
  double lower() const { return m_lower; }
  /// 0 for a log2 histogram; an auto-width histogram's current width.
  double bucket_width() const { return m_width; }
  bool log2() const { return m_log2; }
  bool auto_width() const { return m_auto; }
  const std::vector<uint64_t>& buckets() const { return m_buckets; }
  uint64_t underflow() const { return m_underflow; }
  uint64_t overflow() const { return m_overflow; }
  uint64_t nan_count() const { return m_nan; }

  const char* type() const override { return "histogram"; }
  void reset() override;
  nlohmann::json to_json() const override;
  std::string value_text() const override;

private:
  /// sample_integer() of a log2 histogram: the bucket from the highest set bit (exact above
  /// 2^53 too).
  void sample_log2(uint64_t v);
  /// Auto-width: doubles the bucket width (merging bucket pairs) until `v` falls in a bucket,
  /// or the width reached MAX_AUTO_WIDTH.
  void widen_to(double v);
  /// sample_integer()'s bucket for `v` at or past the last edge (counted in min, max, count
  /// and sum already): overflow, or an auto-width histogram widens first.
  [[gnu::cold, gnu::noinline]] void sample_past_the_end(uint64_t v);
  /// Whole numbers below this convert to double exactly, with exact differences.
  static constexpr uint64_t INTEGER_LIMIT = uint64_t{1} << 52;
  double m_lower;
  double m_width;
  bool m_log2 = false;
  bool m_auto = false;
  // sample_integer() below this (INTEGER_LIMIT, else 0): lower a whole number in [0, 2^52),
  // width a power of two in [1, 2^52]; 0 for a log2 histogram
  uint64_t m_integer_limit = 0;
  uint64_t m_lower_integer = 0;
  unsigned m_width_shift = 0;
  std::vector<uint64_t> m_buckets;
  uint64_t m_underflow = 0;
  uint64_t m_overflow = 0;
  uint64_t m_nan = 0;
  uint64_t m_count = 0;
  double m_sum = 0.0;
  // No sample yet: +inf and -inf, so that the first sample sets both (count() guards reads).
  double m_min = std::numeric_limits<double>::infinity();
  double m_max = -std::numeric_limits<double>::infinity();
};

/// A value computed from other stats when dumped (e.g. bytes / cycles).
class Formula final : public Stat {
public:
  Formula(std::string name, std::string unit, std::string desc, std::function<double()> f);
  /// Evaluates the function now; an exception from it becomes a StatError naming the formula.
  double value() const;

  const char* type() const override { return "formula"; }
  void reset() override {}
  nlohmann::json to_json() const override;
  std::string value_text() const override;

private:
  std::function<double()> m_function;
};

/// Points (x, y) in the order added, e.g. rays completed over simulated cycles. `unit` is y's,
/// `x_unit` x's. JSON: "points": [[x, y], ...] and "count".
class Series final : public Stat {
public:
  Series(std::string name, std::string unit, std::string desc, std::string x_unit);
  void add(double x, double y) { m_points.emplace_back(x, y); }
  const std::vector<std::pair<double, double>>& points() const { return m_points; }
  const std::string& x_unit() const { return m_x_unit; }

  const char* type() const override { return "series"; }
  void reset() override { m_points.clear(); }
  nlohmann::json to_json() const override;
  std::string value_text() const override;

private:
  std::string m_x_unit;
  std::vector<std::pair<double, double>> m_points;
};

/// One quantity split into named parts (bytes read per memory region, instructions per
/// function group). JSON: "value": {part: amount, ...} (parts sorted by name) and "total".
class Breakdown final : public Stat {
public:
  Breakdown(std::string name, std::string unit, std::string desc);
  void add(const std::string& part, uint64_t amount) { m_parts[part] += amount; }
  const std::map<std::string, uint64_t>& parts() const { return m_parts; }
  uint64_t total() const;

  const char* type() const override { return "breakdown"; }
  void reset() override { m_parts.clear(); }
  nlohmann::json to_json() const override;
  std::string value_text() const override;

private:
  std::map<std::string, uint64_t> m_parts;
};

/// A string, such as the build's provenance (version, git commit). JSON: "value": "the text".
class Text final : public Stat {
public:
  using Stat::Stat;
  void set(std::string v) { m_value = std::move(v); }
  const std::string& value() const { return m_value; }

  const char* type() const override { return "text"; }
  void reset() override { m_value.clear(); }
  nlohmann::json to_json() const override;
  std::string value_text() const override { return m_value; }

private:
  std::string m_value;
};

/// A named set of stats and child groups. A group's full path is "parent.path().name" (a root
/// group with an empty name adds no prefix). Names are non-empty and contain no '.' or
/// whitespace; a stat or child name used twice in one group is a StatError naming the full path.
/// Groups are neither copyable nor movable: parents and stats refer to them by address.
class StatGroup {
public:
  explicit StatGroup(std::string name);           // a root group
  StatGroup(StatGroup& parent, std::string name); // a child group; full name "parent.name"
  ~StatGroup();
  StatGroup(const StatGroup&) = delete;
  StatGroup& operator=(const StatGroup&) = delete;

  Counter& counter(std::string name, std::string unit, std::string desc);
  Scalar& scalar(std::string name, std::string unit, std::string desc);
  Histogram& histogram(std::string name, std::string unit, std::string desc, double bucket_width,
                       size_t buckets);
  /// Buckets start at `lower` instead of 0.
  Histogram& histogram(std::string name, std::string unit, std::string desc, double bucket_width,
                       size_t buckets, double lower);
  /// Log2 buckets: [0, 1), [1, 2), [2, 4), ... (`buckets` of them).
  Histogram& log2_histogram(std::string name, std::string unit, std::string desc, size_t buckets);
  /// Auto-width buckets from 0 (width 1, doubling as samples need; `buckets` even).
  Histogram& auto_histogram(std::string name, std::string unit, std::string desc, size_t buckets);
  void formula(std::string name, std::string unit, std::string desc, std::function<double()> f);
  Series& series(std::string name, std::string unit, std::string desc, std::string x_unit);
  Breakdown& breakdown(std::string name, std::string unit, std::string desc);
  Text& text(std::string name, std::string unit, std::string desc);
  /// A child group owned by this group (for per-instance groups made in a loop).
  StatGroup& child(std::string name);
  /// The descendant group at dotted `path` ("simt.core3"), made where missing (owned by its
  /// parent); a path element that names a stat is a StatError.
  StatGroup& group(const std::string& path);

  const std::string& name() const { return m_name; }
  const std::string& path() const { return m_path; }

  /// Flat: {"bus.cpu0.requests": {"type":..,"value":..,"unit":..,"desc":..}, ...} for this group
  /// and all children. Keys sort byte-wise by full path (nlohmann::json objects are ordered).
  nlohmann::json to_json() const;
  /// Counters, scalars and histograms to zero, texts empty, recursively (formulas follow their
  /// inputs).
  void reset();

  /// Visits every stat of this group and its children in full-path order.
  void for_each(const std::function<void(const std::string& path, const Stat& stat)>& f) const;
  /// The stat at `relative_path` below this group ("module0.bytes_read"), or nullptr.
  const Stat* find(const std::string& relative_path) const;
  /// One line per stat, full-path order: "<path>  <value>  <unit>" in aligned columns.
  std::string summary() const;
  /// Writes to_json() to `path` (pretty, trailing newline); throws StatError naming the file.
  void write_json(const std::string& path) const;

private:
  struct Entry {
    std::string name;
    Stat* stat = nullptr; // exactly one of stat and group is set
    StatGroup* group = nullptr;
  };

  template <typename S, typename... Args>
  S& add_stat(std::string name, Args&&... args);
  void check_name(const std::string& name, const char* what) const;
  void attach(StatGroup& child);
  void detach(const StatGroup& child);
  void collect(std::vector<std::pair<std::string, const Stat*>>& out) const;

  std::string m_name;
  std::string m_path;
  StatGroup* m_parent = nullptr;
  std::vector<Entry> m_entries; // declaration order
  std::deque<std::unique_ptr<Stat>> m_stats;
  std::deque<std::unique_ptr<StatGroup>> m_owned_children;
};

} // namespace vp
