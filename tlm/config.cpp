#include "tlm/config.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace vp {

namespace {

/// The top-level object of provenance that write_effective() adds and load_json() skips.
constexpr const char* PROVENANCE = "provenance";

const char* json_kind(const nlohmann::json& j) {
  switch (j.type()) {
  case nlohmann::json::value_t::null:
    return "null";
  case nlohmann::json::value_t::boolean:
    return "a boolean";
  case nlohmann::json::value_t::number_integer:
  case nlohmann::json::value_t::number_unsigned:
    return "an integer";
  case nlohmann::json::value_t::number_float:
    return "a number";
  case nlohmann::json::value_t::string:
    return "a string";
  case nlohmann::json::value_t::array:
    return "an array";
  case nlohmann::json::value_t::object:
    return "an object";
  default:
    return "an unsupported JSON value";
  }
}

bool valid_segment_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-';
}

/// Keys are dot-separated non-empty segments of [A-Za-z0-9_-].
void check_key(const std::string& key, const std::string& origin) {
  const std::string where = origin.empty() ? "" : fmt::format(" ({})", origin);
  if (key.empty())
    throw ConfigError(fmt::format("empty config key{}", where));
  bool segment_empty = true;
  for (char c : key) {
    if (c == '.') {
      if (segment_empty)
        break;
      segment_empty = true;
    } else if (valid_segment_char(c)) {
      segment_empty = false;
    } else {
      throw ConfigError(fmt::format(
          "invalid config key '{}'{}: character '{}' is not allowed (keys are dot-separated "
          "names of letters, digits, '_' and '-')",
          key, where, c));
    }
  }
  if (segment_empty)
    throw ConfigError(
        fmt::format("invalid config key '{}'{}: empty name between dots", key, where));
}

std::string trim(const std::string& s) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  size_t b = 0;
  size_t e = s.size();
  while (b < e && is_space(s[b]))
    ++b;
  while (e > b && is_space(s[e - 1]))
    --e;
  return s.substr(b, e - b);
}

/// Levenshtein distance (insert, delete, substitute all cost 1).
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

void flatten(const nlohmann::json& j, const std::string& prefix, const std::string& origin,
             std::map<std::string, nlohmann::json>& out) {
  for (const auto& [name, value] : j.items()) {
    std::string key = prefix;
    if (!key.empty())
      key += '.';
    key += name;
    check_key(key, origin);
    if (value.is_object()) {
      flatten(value, key, origin, out);
    } else if (!out.emplace(key, value).second) {
      throw ConfigError(fmt::format(
          "config key '{}' is given twice in {} (nested and as a dotted key)", key, origin));
    }
  }
}

/// Parses an integer: optional sign, decimal or 0x/0X hexadecimal digits. A magnitude beyond
/// uint64 sets `too_big`.
bool parse_integer(const std::string& text, bool& negative, uint64_t& magnitude, bool& too_big) {
  const char* p = text.data();
  const char* end = p + text.size();
  negative = false;
  too_big = false;
  if (p != end && (*p == '-' || *p == '+')) {
    negative = *p == '-';
    ++p;
  }
  int base = 10;
  if (end - p > 2 && p[0] == '0' && (p[1] == 'x' || p[1] == 'X')) {
    base = 16;
    p += 2;
  }
  if (p == end)
    return false;
  const auto [ptr, ec] = std::from_chars(p, end, magnitude, base);
  too_big = ec == std::errc::result_out_of_range;
  return (ec == std::errc() || too_big) && ptr == end;
}

} // namespace

// ---- Conversion of given values to the declared type ----

nlohmann::json Config::convert(const std::string& key, const Given& given, const KeyType& type) {
  const std::string shown =
      given.is_text ? fmt::format("'{}'", given.raw.get<std::string>()) : given.raw.dump();
  const auto fail = [&](const std::string& reason) {
    return ConfigError(fmt::format("config key '{}' ({}): invalid value {} for type {}: {}", key,
                                   given.origin, shown, type.name, reason));
  };
  // Text (from --set, or a JSON string for a non-string key) is parsed as the declared type.
  const bool text = given.is_text ||
                    (given.raw.is_string() && type.kind != Kind::STRING && type.kind != Kind::ENUM);
  const std::string raw_text = given.raw.is_string() ? given.raw.get<std::string>() : "";

  switch (type.kind) {
  case Kind::BOOL: {
    if (!text) {
      if (!given.raw.is_boolean())
        throw fail(fmt::format("expected true or false, got {}", json_kind(given.raw)));
      return given.raw;
    }
    const std::string t = trim(raw_text);
    if (t == "true" || t == "1")
      return true;
    if (t == "false" || t == "0")
      return false;
    throw fail("expected true, false, 1 or 0");
  }
  case Kind::INT:
  case Kind::UINT: {
    const std::string range = fmt::format("[{}, {}]", type.min, type.max);
    bool negative = false;
    bool too_big = false;
    uint64_t magnitude = 0;
    if (text) {
      if (!parse_integer(trim(raw_text), negative, magnitude, too_big))
        throw fail("not an integer (decimal or 0x hexadecimal)");
    } else if (given.raw.is_number_unsigned()) {
      magnitude = given.raw.get<uint64_t>();
    } else if (given.raw.is_number_integer()) {
      const int64_t v = given.raw.get<int64_t>();
      negative = v < 0;
      magnitude = negative ? 0 - static_cast<uint64_t>(v) : static_cast<uint64_t>(v);
    } else if (given.raw.is_number_float()) {
      // An integral float (1e6, 4.0) is accepted; 1.5 is not.
      const double v = given.raw.get<double>();
      if (!std::isfinite(v) || std::floor(v) != v)
        throw fail("not an integer");
      negative = v < 0;
      const double m = std::fabs(v);
      too_big = m >= 18446744073709551616.0; // 2^64
      magnitude = too_big ? 0 : static_cast<uint64_t>(m);
    } else {
      throw fail(fmt::format("expected an integer, got {}", json_kind(given.raw)));
    }
    if (too_big)
      throw fail(fmt::format("out of range {}", range));
    if (negative && magnitude != 0) {
      const uint64_t limit = 0 - static_cast<uint64_t>(type.min); // |min|
      if (type.kind == Kind::UINT || magnitude > limit)
        throw fail(fmt::format("out of range {}", range));
      return static_cast<int64_t>(0 - magnitude);
    }
    if (magnitude > type.max)
      throw fail(fmt::format("out of range {}", range));
    if (type.kind == Kind::INT)
      return static_cast<int64_t>(magnitude);
    return magnitude;
  }
  case Kind::DOUBLE: {
    double v = 0.0;
    if (text) {
      const std::string t = trim(raw_text);
      char* end = nullptr;
      errno = 0;
      v = t.empty() ? 0.0 : std::strtod(t.c_str(), &end);
      if (t.empty() || end != t.c_str() + t.size())
        throw fail("not a number");
      if (errno == ERANGE && std::isinf(v))
        throw fail("out of range");
    } else if (given.raw.is_number()) {
      v = given.raw.get<double>();
    } else {
      throw fail(fmt::format("expected a number, got {}", json_kind(given.raw)));
    }
    if (!std::isfinite(v))
      throw fail("must be finite");
    return v;
  }
  case Kind::STRING:
    if (!given.raw.is_string())
      throw fail(fmt::format("expected a string, got {}", json_kind(given.raw)));
    return given.raw;
  case Kind::ENUM: {
    if (!given.raw.is_string())
      throw fail(fmt::format("expected a string, got {}", json_kind(given.raw)));
    const std::string v = given.raw.get<std::string>();
    if (std::find(type.allowed.begin(), type.allowed.end(), v) == type.allowed.end())
      throw fail(fmt::format("expected one of: {}", fmt::join(type.allowed, ", ")));
    return v;
  }
  }
  throw fail("unknown type");
}

// ---- Sources of values ----

void Config::load_json_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError(fmt::format("cannot read config file '{}': it is a directory", path));
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ConfigError(fmt::format("cannot read config file '{}': {}", path, std::strerror(errno)));
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad())
    throw ConfigError(fmt::format("error reading config file '{}'", path));
  load_json_text(buffer.str(), path);
}

void Config::load_json_text(const std::string& text, const std::string& path) {
  const std::string origin = fmt::format("file '{}'", path);

  // A key given twice in one object is an error (nlohmann keeps the last one silently).
  std::vector<std::set<std::string>> open_objects;
  const nlohmann::json::parser_callback_t check_duplicates =
      [&](int /*depth*/, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
        using Event = nlohmann::json::parse_event_t;
        if (event == Event::object_start) {
          open_objects.emplace_back();
        } else if (event == Event::object_end) {
          open_objects.pop_back();
        } else if (event == Event::key && !open_objects.empty()) {
          const std::string key = parsed.get<std::string>();
          if (!open_objects.back().insert(key).second)
            throw ConfigError(
                fmt::format("config file '{}': key '{}' appears twice in one object", path, key));
        }
        return true;
      };

  nlohmann::json values;
  try {
    values = nlohmann::json::parse(text, check_duplicates, /*allow_exceptions=*/true,
                                   /*ignore_comments=*/true);
  } catch (const nlohmann::json::parse_error& e) {
    // Report line and column of the byte where parsing stopped (e.byte is 1-based).
    size_t line = 1;
    size_t column = 1;
    const size_t stop = std::min<size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    for (size_t i = 0; i < stop; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string reason = e.what();
    const auto colon = reason.find(": ", reason.find("column"));
    if (colon != std::string::npos)
      reason = reason.substr(colon + 2);
    throw ConfigError(
        fmt::format("config file '{}': malformed JSON at line {}, column {} (byte {}): {}", path,
                    line, column, e.byte, reason));
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond double's range (1e400): nlohmann gives no position for it.
    std::string reason = e.what();
    const auto bracket = reason.find("] ");
    if (bracket != std::string::npos)
      reason = reason.substr(bracket + 2);
    throw ConfigError(fmt::format("config file '{}': malformed JSON: {}", path, reason));
  }
  load_json(values, origin);
}

void Config::load_json(const nlohmann::json& values, const std::string& origin) {
  if (!values.is_object())
    throw ConfigError(fmt::format("config {}: the top level must be a JSON object, got {}", origin,
                                  json_kind(values)));
  // A written config.json's provenance object is no configuration: skipped (write_effective).
  const nlohmann::json* source = &values;
  nlohmann::json without_provenance;
  if (values.contains(PROVENANCE) && values[PROVENANCE].is_object()) {
    without_provenance = values;
    without_provenance.erase(PROVENANCE);
    source = &without_provenance;
  }
  std::map<std::string, nlohmann::json> flat;
  flatten(*source, "", origin, flat);
  std::vector<std::pair<std::string, Given>> given;
  given.reserve(flat.size());
  for (auto& [key, value] : flat) {
    if (value.is_null())
      throw ConfigError(fmt::format("config key '{}' ({}): null is not a value", key, origin));
    given.emplace_back(key, Given{std::move(value), false, origin});
  }
  apply(given);
}

void Config::set_from_string(const std::string& key_eq_value) {
  const auto eq = key_eq_value.find('=');
  if (eq == std::string::npos)
    throw ConfigError(
        fmt::format("--set '{}': expected key=value (e.g. memory.latency=100)", key_eq_value));
  const std::string key = trim(key_eq_value.substr(0, eq));
  check_key(key, fmt::format("--set '{}'", key_eq_value));
  std::string value = key_eq_value.substr(eq + 1);
  // Values end up in config.json: a string nlohmann cannot dump must not get that far.
  try {
    (void)nlohmann::json(value).dump();
  } catch (const nlohmann::json::type_error&) {
    throw ConfigError(fmt::format("--set {}=...: the value is not valid UTF-8", key));
  }
  apply({{key, Given{std::move(value), true, "--set"}}});
}

void Config::apply(const std::vector<std::pair<std::string, Given>>& values) {
  // Check every value against its declaration first, so a failure applies nothing.
  std::vector<nlohmann::json> typed(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    const auto it = m_entries.find(values[i].first);
    if (it != m_entries.end() && it->second.declared)
      typed[i] = convert(values[i].first, values[i].second, it->second.type);
  }
  for (size_t i = 0; i < values.size(); ++i) {
    Entry& e = m_entries[values[i].first];
    e.given = values[i].second;
    if (e.declared)
      e.value = std::move(typed[i]);
  }
}

// ---- Declarations ----

const nlohmann::json& Config::declare(const std::string& key, KeyType type,
                                      nlohmann::json default_value, std::string desc) {
  check_key(key, "");
  if (key == PROVENANCE || key.rfind(std::string(PROVENANCE) + ".", 0) == 0)
    throw ConfigError(fmt::format(
        "config key '{}': '{}' is reserved for a written config's provenance", key, PROVENANCE));
  // Integers are stored as int64 (signed types) or uint64 (unsigned types).
  if (type.kind == Kind::INT)
    default_value = default_value.get<int64_t>();
  else if (type.kind == Kind::UINT)
    default_value = default_value.get<uint64_t>();
  else if (type.kind == Kind::DOUBLE && !std::isfinite(default_value.get<double>()))
    throw ConfigError(fmt::format("config key '{}': default must be finite", key));

  auto it = m_entries.find(key);
  if (it != m_entries.end() && it->second.declared) {
    const Entry& e = it->second;
    if (!(e.type == type))
      throw ConfigError(
          fmt::format("config key '{}' is declared twice with different types ({} and "
                      "{})",
                      key, e.type.name, type.name));
    if (e.default_value != default_value)
      throw ConfigError(
          fmt::format("config key '{}' is declared twice with different defaults ({} and {})", key,
                      e.default_value.dump(), default_value.dump()));
    return e.value;
  }

  if (desc.empty())
    throw ConfigError(fmt::format("config key '{}' is declared without a description", key));
  // A key cannot be both a value and a group of values ("a.b" and "a.b.c").
  for (size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', dot + 1)) {
    const auto parent = m_entries.find(key.substr(0, dot));
    if (parent != m_entries.end() && parent->second.declared)
      throw ConfigError(
          fmt::format("config key '{}' conflicts with declared key '{}'", key, parent->first));
  }
  const std::string prefix = key + ".";
  for (auto child = m_entries.lower_bound(prefix);
       child != m_entries.end() && child->first.compare(0, prefix.size(), prefix) == 0; ++child)
    if (child->second.declared)
      throw ConfigError(
          fmt::format("config key '{}' conflicts with declared key '{}'", key, child->first));

  Entry& e = m_entries[key];
  nlohmann::json value = default_value;
  if (e.given)
    value = convert(key, *e.given, type);
  e.declared = true;
  e.type = std::move(type);
  e.default_value = std::move(default_value);
  e.value = std::move(value);
  e.desc = std::move(desc);
  return e.value;
}

std::string Config::get_enum(const std::string& key, std::string default_value,
                             std::vector<std::string> allowed, std::string desc) {
  if (allowed.empty())
    throw ConfigError(fmt::format("config key '{}': enum without allowed values", key));
  for (size_t i = 0; i < allowed.size(); ++i)
    if (std::find(allowed.begin(), allowed.begin() + static_cast<std::ptrdiff_t>(i), allowed[i]) !=
        allowed.begin() + static_cast<std::ptrdiff_t>(i))
      throw ConfigError(
          fmt::format("config key '{}': allowed value '{}' is listed twice", key, allowed[i]));
  if (std::find(allowed.begin(), allowed.end(), default_value) == allowed.end())
    throw ConfigError(fmt::format("config key '{}': default '{}' is not one of: {}", key,
                                  default_value, fmt::join(allowed, ", ")));
  KeyType type;
  type.kind = Kind::ENUM;
  type.name = "enum";
  type.allowed = std::move(allowed);
  return declare(key, std::move(type), std::move(default_value), std::move(desc))
      .get<std::string>();
}

// ---- Reports ----

void Config::check_unused() const {
  std::vector<std::string> problems;
  for (const auto& [key, e] : m_entries) {
    if (e.declared || !e.given)
      continue;
    // Nearest declared key; ties go to the first in sorted order.
    const std::string* nearest = nullptr;
    size_t best = std::numeric_limits<size_t>::max();
    for (const auto& [other, o] : m_entries) {
      if (!o.declared)
        continue;
      const size_t d = edit_distance(key, other);
      if (d < best) {
        best = d;
        nearest = &other;
      }
    }
    std::string line = fmt::format("unknown config key '{}'", key);
    if (nearest && best <= std::max<size_t>(3, key.size() / 2))
      line += fmt::format(" (did you mean '{}'?)", *nearest);
    line += fmt::format(" [from {}]", e.given->origin);
    problems.push_back(std::move(line));
  }
  if (!problems.empty())
    throw ConfigError(fmt::format("{}", fmt::join(problems, "\n")));
}

nlohmann::json Config::effective() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, e] : m_entries) {
    if (!e.declared)
      continue;
    // Walk by object keys (a json_pointer would turn a segment like "0" into an array index).
    nlohmann::json* node = &j;
    size_t begin = 0;
    for (size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', begin)) {
      node = &(*node)[key.substr(begin, dot - begin)];
      begin = dot + 1;
    }
    (*node)[key.substr(begin)] = e.value;
  }
  return j;
}

nlohmann::json Config::describe() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, e] : m_entries) {
    if (!e.declared)
      continue;
    nlohmann::json d = {{"type", e.type.name},
                        {"default", e.default_value},
                        {"value", e.value},
                        {"source", e.given ? e.given->origin : "default"},
                        {"desc", e.desc}};
    if (e.type.kind == Kind::ENUM)
      d["allowed"] = e.type.allowed;
    j[key] = std::move(d);
  }
  return j;
}

void Config::write_effective(const std::string& path, const nlohmann::json& provenance) const {
  nlohmann::json j = effective();
  if (provenance.is_object())
    j[PROVENANCE] = provenance;
  const std::string text = j.dump(2) + "\n";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out)
    throw ConfigError(fmt::format("cannot write config file '{}': {}", path, std::strerror(errno)));
  out << text;
  out.close();
  if (!out)
    throw ConfigError(fmt::format("error writing config file '{}'", path));
}

std::string Config::help_text(const std::string& prefix) const {
  struct Row {
    std::string key, type, def, desc;
  };
  std::vector<Row> rows;
  size_t widths[3] = {3, 4, 7};
  for (const auto& [key, e] : m_entries) {
    if (!e.declared || key.compare(0, prefix.size(), prefix) != 0)
      continue;
    std::string desc = e.desc;
    if (e.type.kind == Kind::ENUM)
      desc += fmt::format(" (one of: {})", fmt::join(e.type.allowed, ", "));
    rows.push_back({key, e.type.name, e.default_value.dump(), std::move(desc)});
    widths[0] = std::max(widths[0], rows.back().key.size());
    widths[1] = std::max(widths[1], rows.back().type.size());
    widths[2] = std::max(widths[2], rows.back().def.size());
  }
  std::string text = fmt::format("{:<{}}  {:<{}}  {:<{}}  {}\n", "key", widths[0], "type",
                                 widths[1], "default", widths[2], "description");
  for (const auto& r : rows)
    text += fmt::format("{:<{}}  {:<{}}  {:<{}}  {}\n", r.key, widths[0], r.type, widths[1], r.def,
                        widths[2], r.desc);
  return text;
}

bool Config::is_declared(const std::string& key) const {
  const auto it = m_entries.find(key);
  return it != m_entries.end() && it->second.declared;
}

bool Config::is_given(const std::string& key) const {
  const auto it = m_entries.find(key);
  return it != m_entries.end() && it->second.given.has_value();
}

} // namespace vp
