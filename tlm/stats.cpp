#include "tlm/stats.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

namespace vp {

namespace {

/// JSON has no NaN or infinity: such values dump as null.
nlohmann::json finite_or_null(double v) {
  if (std::isfinite(v))
    return v;
  return nullptr;
}

std::string number_text(double v) {
  return fmt::format("{:.6g}", v);
}

nlohmann::json entry(const Stat& s) {
  return {{"type", s.type()}, {"unit", s.unit()}, {"desc", s.desc()}};
}

std::string join_path(const std::string& prefix, const std::string& name) {
  return prefix.empty() ? name : prefix + "." + name;
}

} // namespace

Stat::Stat(std::string name, std::string unit, std::string desc)
    : m_name(std::move(name)), m_path(m_name), m_unit(std::move(unit)), m_desc(std::move(desc)) {}

// ---- Counter, Scalar ----

nlohmann::json Counter::to_json() const {
  auto j = entry(*this);
  j["value"] = m_value;
  return j;
}

std::string Counter::value_text() const {
  return std::to_string(m_value);
}

nlohmann::json Scalar::to_json() const {
  auto j = entry(*this);
  j["value"] = finite_or_null(m_value);
  return j;
}

std::string Scalar::value_text() const {
  return number_text(m_value);
}

// ---- Histogram ----

void Histogram::check_shape(const std::string& who, double bucket_width, size_t buckets,
                            double lower) {
  if (!(bucket_width > 0.0) || !std::isfinite(bucket_width))
    throw StatError(fmt::format("histogram '{}': bucket width must be positive and finite, got {}",
                                who, bucket_width));
  if (buckets == 0)
    throw StatError(fmt::format("histogram '{}': needs at least one bucket", who));
  if (!std::isfinite(lower))
    throw StatError(fmt::format("histogram '{}': lower bound must be finite, got {}", who, lower));
}

void Histogram::check_shape(const std::string& who, Log2Buckets shape) {
  if (shape.buckets == 0 || shape.buckets > MAX_LOG2_BUCKETS)
    throw StatError(fmt::format("histogram '{}': a log2 histogram needs 1 to {} buckets, got {}",
                                who, MAX_LOG2_BUCKETS, shape.buckets));
}

void Histogram::check_shape(const std::string& who, AutoWidth shape) {
  if (shape.buckets < 2 || shape.buckets % 2 != 0)
    throw StatError(fmt::format(
        "histogram '{}': an auto-width histogram needs an even number of buckets (2 or more), "
        "got {}",
        who, shape.buckets));
}

Histogram::Histogram(std::string name, std::string unit, std::string desc, AutoWidth shape)
    : Histogram(std::move(name), std::move(unit), std::move(desc), 1.0, shape.buckets, 0.0) {
  check_shape(this->name(), shape);
  m_auto = true;
}

void Histogram::widen_to(double v) {
  const size_t n = m_buckets.size();
  while (v >= m_lower + m_width * static_cast<double>(n) && m_width < MAX_AUTO_WIDTH) {
    for (size_t i = 0; i < n / 2; ++i)
      m_buckets[i] = m_buckets[2 * i] + m_buckets[2 * i + 1];
    std::fill(m_buckets.begin() + static_cast<std::ptrdiff_t>(n / 2), m_buckets.end(), 0);
    m_width *= 2.0;
    ++m_width_shift;
  }
}

void Histogram::sample_past_the_end(uint64_t v) {
  if (!m_auto) {
    ++m_overflow;
    return;
  }
  widen_to(static_cast<double>(v));
  ++m_buckets[(v - m_lower_integer) >> m_width_shift];
}

Histogram::Histogram(std::string name, std::string unit, std::string desc, Log2Buckets shape)
    : Stat(std::move(name), std::move(unit), std::move(desc)), m_lower(0.0), m_width(0.0),
      m_log2(true) {
  check_shape(this->name(), shape);
  m_buckets.assign(shape.buckets, 0);
}

void Histogram::sample_log2(uint64_t v) {
  const double d = static_cast<double>(v);
  m_min = std::min(m_min, d);
  m_max = std::max(m_max, d);
  ++m_count;
  m_sum += d;
  const uint64_t bucket = v ? 64 - static_cast<unsigned>(__builtin_clzll(v)) : 0;
  if (bucket >= m_buckets.size())
    ++m_overflow;
  else
    ++m_buckets[bucket];
}

Histogram::Histogram(std::string name, std::string unit, std::string desc, double bucket_width,
                     size_t buckets, double lower)
    : Stat(std::move(name), std::move(unit), std::move(desc)), m_lower(lower),
      m_width(bucket_width) {
  check_shape(this->name(), bucket_width, buckets, lower);
  m_buckets.assign(buckets, 0);
  const double limit = static_cast<double>(INTEGER_LIMIT);
  if (lower >= 0.0 && lower < limit && std::floor(lower) == lower && bucket_width >= 1.0 &&
      bucket_width <= limit) {
    const auto width = static_cast<uint64_t>(bucket_width);
    if (static_cast<double>(width) == bucket_width && (width & (width - 1)) == 0) {
      m_integer_limit = INTEGER_LIMIT;
      m_lower_integer = static_cast<uint64_t>(lower);
      m_width_shift = static_cast<unsigned>(__builtin_ctzll(width));
    }
  }
}

void Histogram::sample(double v, uint64_t count) {
  if (count == 0)
    return;
  if (std::isnan(v)) {
    m_nan += count;
    return;
  }
  m_min = std::min(m_min, v);
  m_max = std::max(m_max, v);
  m_count += count;
  m_sum += v * static_cast<double>(count);
  if (v < m_lower) {
    m_underflow += count;
    return;
  }
  if (m_log2) {
    int exponent = 0; // v in [2^(exponent-1), 2^exponent)
    if (v >= 1.0 && std::isfinite(v))
      std::frexp(v, &exponent);
    const size_t bucket = std::isfinite(v) ? static_cast<size_t>(exponent) : m_buckets.size();
    if (bucket >= m_buckets.size())
      m_overflow += count;
    else
      m_buckets[bucket] += count;
    return;
  }
  double position = (v - m_lower) / m_width;
  if (m_auto && position >= static_cast<double>(m_buckets.size()) && std::isfinite(v)) {
    widen_to(v);
    position = (v - m_lower) / m_width;
  }
  if (position >= static_cast<double>(m_buckets.size()))
    m_overflow += count;
  else
    m_buckets[static_cast<size_t>(position)] += count;
}

void Histogram::reset() {
  std::fill(m_buckets.begin(), m_buckets.end(), 0);
  if (m_auto) { // back to the first width, so that the same samples give the same buckets
    m_width = 1.0;
    m_width_shift = 0;
  }
  m_underflow = m_overflow = m_nan = m_count = 0;
  m_sum = 0.0;
  m_min = std::numeric_limits<double>::infinity();
  m_max = -std::numeric_limits<double>::infinity();
}

nlohmann::json Histogram::to_json() const {
  auto j = entry(*this);
  j["count"] = m_count;
  j["sum"] = finite_or_null(m_sum);
  j["min"] = m_count ? finite_or_null(m_min) : nullptr;
  j["max"] = m_count ? finite_or_null(m_max) : nullptr;
  j["mean"] = m_count ? finite_or_null(mean()) : nullptr;
  j["scale"] = m_log2 ? "log2" : "linear";
  j["lower"] = m_lower;
  if (!m_log2)
    j["bucket_width"] = m_width;
  if (m_auto)
    j["auto_width"] = true;
  j["buckets"] = m_buckets;
  j["underflow"] = m_underflow;
  j["overflow"] = m_overflow;
  j["nan"] = m_nan;
  return j;
}

std::string Histogram::value_text() const {
  if (m_count == 0)
    return m_nan ? fmt::format("n=0 nan={}", m_nan) : "n=0";
  std::string text = fmt::format("n={} mean={} min={} max={}", m_count, number_text(mean()),
                                 number_text(m_min), number_text(m_max));
  if (m_underflow)
    text += fmt::format(" under={}", m_underflow);
  if (m_overflow)
    text += fmt::format(" over={}", m_overflow);
  if (m_nan)
    text += fmt::format(" nan={}", m_nan);
  return text;
}

// ---- Formula ----

Formula::Formula(std::string name, std::string unit, std::string desc, std::function<double()> f)
    : Stat(std::move(name), std::move(unit), std::move(desc)), m_function(std::move(f)) {
  if (!m_function)
    throw StatError(fmt::format("formula '{}': no function given", this->name()));
}

double Formula::value() const {
  try {
    return m_function();
  } catch (const std::exception& e) {
    throw StatError(fmt::format("formula '{}' failed: {}", path(), e.what()));
  }
}

nlohmann::json Formula::to_json() const {
  auto j = entry(*this);
  j["value"] = finite_or_null(value());
  return j;
}

std::string Formula::value_text() const {
  return number_text(value());
}

// ---- Series ----

Series::Series(std::string name, std::string unit, std::string desc, std::string x_unit)
    : Stat(std::move(name), std::move(unit), std::move(desc)), m_x_unit(std::move(x_unit)) {}

nlohmann::json Series::to_json() const {
  auto j = entry(*this);
  j["x_unit"] = m_x_unit;
  j["count"] = m_points.size();
  nlohmann::json points = nlohmann::json::array();
  for (const auto& [x, y] : m_points)
    points.push_back({finite_or_null(x), finite_or_null(y)});
  j["points"] = std::move(points);
  return j;
}

std::string Series::value_text() const {
  if (m_points.empty())
    return "0 points";
  return fmt::format("{} points, last ({}, {})", m_points.size(),
                     number_text(m_points.back().first), number_text(m_points.back().second));
}

// ---- Breakdown ----

Breakdown::Breakdown(std::string name, std::string unit, std::string desc)
    : Stat(std::move(name), std::move(unit), std::move(desc)) {}

uint64_t Breakdown::total() const {
  uint64_t t = 0;
  for (const auto& [part, amount] : m_parts)
    t += amount;
  return t;
}

nlohmann::json Breakdown::to_json() const {
  auto j = entry(*this);
  nlohmann::json parts = nlohmann::json::object();
  for (const auto& [part, amount] : m_parts)
    parts[part] = amount;
  j["value"] = std::move(parts);
  j["total"] = total();
  return j;
}

std::string Breakdown::value_text() const {
  std::string text = fmt::format("{}", total());
  for (const auto& [part, amount] : m_parts)
    text += fmt::format(" {}={}", part, amount);
  return text;
}

// ---- Text ----

nlohmann::json Text::to_json() const {
  auto j = entry(*this);
  j["value"] = m_value;
  return j;
}

// ---- StatGroup ----

StatGroup::StatGroup(std::string name) : m_name(std::move(name)) {
  if (!m_name.empty())
    check_name(m_name, "group"); // m_path is still empty: the message names just the root
  m_path = m_name;
}

StatGroup::StatGroup(StatGroup& parent, std::string name)
    : m_name(std::move(name)), m_path(join_path(parent.path(), m_name)), m_parent(&parent) {
  parent.check_name(m_name, "group");
  parent.attach(*this);
}

StatGroup::~StatGroup() {
  // Owned children detach themselves; groups owned elsewhere may outlive this one.
  m_owned_children.clear();
  for (auto& e : m_entries)
    if (e.group)
      e.group->m_parent = nullptr;
  if (m_parent)
    m_parent->detach(*this);
}

void StatGroup::check_name(const std::string& name, const char* what) const {
  const std::string full = join_path(m_path, name);
  if (name.empty())
    throw StatError(fmt::format("{} name in group '{}' is empty", what, m_path));
  for (char c : name)
    if (c == '.' || std::isspace(static_cast<unsigned char>(c)) ||
        !std::isprint(static_cast<unsigned char>(c)))
      throw StatError(fmt::format(
          "{} name '{}' may not contain '.', whitespace or control characters", what, full));
  for (const auto& e : m_entries)
    if (e.name == name)
      throw StatError(fmt::format("duplicate {} '{}': group '{}' already has a {} named '{}'", what,
                                  full, m_path, e.stat ? "stat" : "group", name));
}

void StatGroup::attach(StatGroup& child) {
  m_entries.push_back({child.m_name, nullptr, &child});
}

void StatGroup::detach(const StatGroup& child) {
  m_entries.erase(std::remove_if(m_entries.begin(), m_entries.end(),
                                 [&](const Entry& e) { return e.group == &child; }),
                  m_entries.end());
}

template <typename S, typename... Args>
S& StatGroup::add_stat(std::string name, Args&&... args) {
  check_name(name, "stat");
  auto stat = std::make_unique<S>(name, std::forward<Args>(args)...);
  stat->m_path = join_path(m_path, name);
  S& ref = *stat;
  m_stats.push_back(std::move(stat));
  m_entries.push_back({std::move(name), &ref, nullptr});
  return ref;
}

Counter& StatGroup::counter(std::string name, std::string unit, std::string desc) {
  return add_stat<Counter>(std::move(name), std::move(unit), std::move(desc));
}

Scalar& StatGroup::scalar(std::string name, std::string unit, std::string desc) {
  return add_stat<Scalar>(std::move(name), std::move(unit), std::move(desc));
}

Histogram& StatGroup::histogram(std::string name, std::string unit, std::string desc,
                                double bucket_width, size_t buckets) {
  return histogram(std::move(name), std::move(unit), std::move(desc), bucket_width, buckets, 0.0);
}

Histogram& StatGroup::histogram(std::string name, std::string unit, std::string desc,
                                double bucket_width, size_t buckets, double lower) {
  Histogram::check_shape(join_path(m_path, name), bucket_width, buckets, lower);
  return add_stat<Histogram>(std::move(name), std::move(unit), std::move(desc), bucket_width,
                             buckets, lower);
}

Histogram& StatGroup::log2_histogram(std::string name, std::string unit, std::string desc,
                                     size_t buckets) {
  Histogram::check_shape(join_path(m_path, name), Histogram::Log2Buckets{buckets});
  return add_stat<Histogram>(std::move(name), std::move(unit), std::move(desc),
                             Histogram::Log2Buckets{buckets});
}

Histogram& StatGroup::auto_histogram(std::string name, std::string unit, std::string desc,
                                     size_t buckets) {
  Histogram::check_shape(join_path(m_path, name), Histogram::AutoWidth{buckets});
  return add_stat<Histogram>(std::move(name), std::move(unit), std::move(desc),
                             Histogram::AutoWidth{buckets});
}

void StatGroup::formula(std::string name, std::string unit, std::string desc,
                        std::function<double()> f) {
  if (!f)
    throw StatError(fmt::format("formula '{}': no function given", join_path(m_path, name)));
  add_stat<Formula>(std::move(name), std::move(unit), std::move(desc), std::move(f));
}

Series& StatGroup::series(std::string name, std::string unit, std::string desc,
                          std::string x_unit) {
  return add_stat<Series>(std::move(name), std::move(unit), std::move(desc), std::move(x_unit));
}

Breakdown& StatGroup::breakdown(std::string name, std::string unit, std::string desc) {
  return add_stat<Breakdown>(std::move(name), std::move(unit), std::move(desc));
}

Text& StatGroup::text(std::string name, std::string unit, std::string desc) {
  return add_stat<Text>(std::move(name), std::move(unit), std::move(desc));
}

StatGroup& StatGroup::child(std::string name) {
  m_owned_children.push_back(std::make_unique<StatGroup>(*this, std::move(name)));
  return *m_owned_children.back();
}

StatGroup& StatGroup::group(const std::string& path) {
  StatGroup* g = this;
  for (size_t start = 0; start <= path.size();) {
    const size_t dot = std::min(path.find('.', start), path.size());
    const std::string name = path.substr(start, dot - start);
    StatGroup* next = nullptr;
    for (const auto& e : g->m_entries)
      if (e.name == name) {
        if (!e.group)
          throw StatError(fmt::format("group '{}': '{}' is a stat, not a group",
                                      join_path(g->m_path, name), name));
        next = e.group;
      }
    g = next ? next : &g->child(name); // child() checks the name
    start = dot + 1;
  }
  return *g;
}

void StatGroup::collect(std::vector<std::pair<std::string, const Stat*>>& out) const {
  for (const auto& e : m_entries) {
    if (e.stat)
      out.emplace_back(e.stat->path(), e.stat);
    else
      e.group->collect(out);
  }
}

void StatGroup::for_each(
    const std::function<void(const std::string& path, const Stat& stat)>& f) const {
  std::vector<std::pair<std::string, const Stat*>> all;
  collect(all);
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [path, stat] : all)
    f(path, *stat);
}

nlohmann::json StatGroup::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  for_each([&](const std::string& path, const Stat& s) { j[path] = s.to_json(); });
  return j;
}

void StatGroup::reset() {
  for (auto& s : m_stats)
    s->reset();
  for (auto& e : m_entries)
    if (e.group)
      e.group->reset();
}

const Stat* StatGroup::find(const std::string& relative_path) const {
  const auto dot = relative_path.find('.');
  const std::string head = relative_path.substr(0, dot);
  for (const auto& e : m_entries) {
    if (e.name != head)
      continue;
    if (dot == std::string::npos)
      return e.stat;
    return e.group ? e.group->find(relative_path.substr(dot + 1)) : nullptr;
  }
  return nullptr;
}

std::string StatGroup::summary() const {
  std::vector<std::array<std::string, 3>> rows;
  size_t path_width = 0;
  size_t value_width = 0;
  for_each([&](const std::string& path, const Stat& s) {
    rows.push_back({path, s.value_text(), s.unit()});
    path_width = std::max(path_width, path.size());
    value_width = std::max(value_width, rows.back()[1].size());
  });
  std::string text;
  for (const auto& [path, value, unit] : rows) {
    std::string line =
        fmt::format("{:<{}}  {:>{}}  {}", path, path_width, value, value_width, unit);
    while (!line.empty() && line.back() == ' ')
      line.pop_back();
    text += line;
    text += '\n';
  }
  return text;
}

void StatGroup::write_json(const std::string& path) const {
  const std::string text = to_json().dump(2) + "\n";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out)
    throw StatError(fmt::format("cannot write stats file '{}': {}", path, std::strerror(errno)));
  out << text;
  out.close();
  if (!out)
    throw StatError(fmt::format("error writing stats file '{}'", path));
}

} // namespace vp
