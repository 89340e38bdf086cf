#pragma once
/// Runtime configuration: hierarchical dotted keys ("memory.latency"), each declared with a type,
/// a default and a description by the code that uses it (get<T>, get_enum). Values come from
/// JSON files and "--set key=value" strings, may be given before the key is declared, and are
/// type-checked when both are known. User and author guide: docs/config.md.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace vp {

/// A bad key, value, file or declaration; the message names the key (and file or origin).
class ConfigError : public std::runtime_error {
public:
  using runtime_error::runtime_error;
};

class Config {
public:
  /// Merges the values of a JSON object file: nested objects flatten to dotted keys, flat dotted
  /// keys are accepted too, "//" and "/* */" comments are allowed; a top-level "provenance"
  /// object (a written config.json's, write_effective()) is skipped. Later values replace earlier
  /// ones. Errors name the file and key (and line/column for malformed JSON); on error nothing
  /// of the file is applied.
  void load_json_file(const std::string& path);
  /// As load_json_file() for the text of a file; `path` names it in errors.
  void load_json_text(const std::string& text, const std::string& path);
  /// As load_json_file() for an already parsed object; `origin` names it in errors.
  void load_json(const nlohmann::json& values, const std::string& origin);
  /// "memory.latency=100" (the argument of --set); the text is parsed as the declared type.
  void set_from_string(const std::string& key_eq_value);

  /// Declares `key` (T: bool, a signed or unsigned integer type, double, std::string) and returns
  /// its value, or `default_value` if none was given. A given value that does not fit T, or a
  /// second declaration with another type or default, throws ConfigError naming the key.
  template <typename T>
  T get(const std::string& key, T default_value, std::string desc);
  /// get() of an integer key whose value must lie in [min, max]; outside it, ConfigError
  /// "config key 'KEY' = VALUE is outside MIN..MAX".
  template <typename T>
  T get_in_range(const std::string& key, T default_value, T min, T max, std::string desc);
  /// A string key with a string-literal default.
  std::string get(const std::string& key, const char* default_value, std::string desc) {
    return get<std::string>(key, std::string(default_value), std::move(desc));
  }
  /// A string key restricted to `allowed` (which must contain the default).
  std::string get_enum(const std::string& key, std::string default_value,
                       std::vector<std::string> allowed, std::string desc);

  /// Throws ConfigError with one line per given-but-never-declared key, each with the nearest
  /// declared key by edit distance: "unknown config key 'a.b' (did you mean 'a.c'?) [from --set]".
  void check_unused() const;
  /// Every declared key with its value, nested by dots: {"memory": {"latency": 100}}. Loading
  /// this object back (load_json) gives the same effective config.
  nlohmann::json effective() const;
  /// Every declared key, flat and sorted: {"memory.latency": {"type", "default", "value",
  /// "source", "desc"[, "allowed"]}}.
  nlohmann::json describe() const;
  /// Writes effective() to `path` (pretty JSON, trailing newline), with `provenance`, when it is
  /// an object, as its top-level "provenance" (load_json() skips that object, so the file loads
  /// back as it is; no key may be declared under "provenance"). Throws ConfigError on failure.
  void write_effective(const std::string& path,
                       const nlohmann::json& provenance = nlohmann::json()) const;
  /// One line per declared key whose name starts with `prefix` (all when empty), sorted, under
  /// a header: key, type, default, description with an enum's allowed values (config --list).
  std::string help_text(const std::string& prefix = "") const;

  bool is_declared(const std::string& key) const;
  /// True if a file or --set gave a value for `key` (declared or not).
  bool is_given(const std::string& key) const;

private:
  enum class Kind : uint8_t { BOOL, INT, UINT, DOUBLE, STRING, ENUM };
  struct KeyType {
    Kind kind = Kind::STRING;
    std::string name; // "uint32", "double", "enum", ...
    int64_t min = 0;  // integer kinds: inclusive range
    uint64_t max = 0;
    std::vector<std::string> allowed; // ENUM
    bool operator==(const KeyType& o) const {
      return kind == o.kind && name == o.name && min == o.min && max == o.max &&
             allowed == o.allowed;
    }
  };
  struct Given {
    nlohmann::json raw; // a JSON value from a file, or the text of a --set
    bool is_text = false;
    std::string origin; // "file 'x.json'", "--set"
  };
  struct Entry {
    bool declared = false;
    KeyType type;
    nlohmann::json default_value;
    nlohmann::json value; // typed: bool, int64 (INT), uint64 (UINT), double, string
    std::string desc;
    std::optional<Given> given;
  };

  template <typename T>
  static KeyType type_of();
  /// Declares (or re-declares) `key` and returns its typed value.
  const nlohmann::json& declare(const std::string& key, KeyType type, nlohmann::json default_value,
                                std::string desc);
  /// Merges already flattened values, all or none.
  void apply(const std::vector<std::pair<std::string, Given>>& values);
  static nlohmann::json convert(const std::string& key, const Given& given, const KeyType& type);

  std::map<std::string, Entry> m_entries;
};

template <typename T>
Config::KeyType Config::type_of() {
  KeyType t;
  if constexpr (std::is_same_v<T, bool>) {
    t.kind = Kind::BOOL;
    t.name = "bool";
  } else if constexpr (std::is_same_v<T, char> || std::is_same_v<T, signed char> ||
                       std::is_same_v<T, unsigned char> || std::is_same_v<T, char16_t> ||
                       std::is_same_v<T, char32_t> || std::is_same_v<T, wchar_t>) {
    static_assert(!std::is_same_v<T, T>,
                  "Config::get: character types (also int8_t/uint8_t) are not supported; use a "
                  "wider integer type");
  } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
    t.kind = Kind::INT;
    t.name = "int" + std::to_string(sizeof(T) * 8);
    t.min = std::numeric_limits<T>::min();
    t.max = static_cast<uint64_t>(std::numeric_limits<T>::max());
  } else if constexpr (std::is_integral_v<T>) {
    t.kind = Kind::UINT;
    t.name = "uint" + std::to_string(sizeof(T) * 8);
    t.max = std::numeric_limits<T>::max();
  } else if constexpr (std::is_same_v<T, double>) {
    t.kind = Kind::DOUBLE;
    t.name = "double";
  } else if constexpr (std::is_same_v<T, std::string>) {
    t.kind = Kind::STRING;
    t.name = "string";
  } else {
    static_assert(!std::is_same_v<T, T>,
                  "Config::get: T must be bool, an integer type, double or std::string");
  }
  return t;
}

template <typename T>
T Config::get(const std::string& key, T default_value, std::string desc) {
  const KeyType type = type_of<T>();
  const nlohmann::json& v = declare(key, type, nlohmann::json(default_value), std::move(desc));
  return v.get<T>();
}

template <typename T>
T Config::get_in_range(const std::string& key, T default_value, T min, T max, std::string desc) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>, "an integer key");
  const T value = get<T>(key, default_value, std::move(desc));
  if (value < min || value > max)
    throw ConfigError("config key '" + key + "' = " + std::to_string(value) + " is outside " +
                      std::to_string(min) + ".." + std::to_string(max));
  return value;
}

} // namespace vp
