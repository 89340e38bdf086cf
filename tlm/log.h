#pragma once
/// Logging for models and tools: one line per event, "[level] component: message".
/// Lines go to stderr (from `warning` up, or from `info` when verbose) and to an optional
/// log file; every line is also counted per level so tests can assert "one log line".

#include <fmt/format.h>

#include <cstdint>
#include <string>
#include <string_view>

namespace vp {

enum class LogLevel : uint8_t { DEBUG, INFO, WARNING, ERROR };

class Log {
public:
  /// The process-wide log.
  static Log& get();

  void write(LogLevel level, std::string_view component, std::string_view message);

  /// Lines at or above `level` reach stderr (default WARNING).
  void set_console_level(LogLevel level) { m_console_level = level; }
  /// Every line from `level` up also goes to `path` (truncated). Empty path closes it. Returns
  /// false (with errno set) when the file cannot be opened.
  bool open_file(const std::string& path, LogLevel level = LogLevel::DEBUG);
  /// Lines written at `level` since the last reset_counts().
  uint64_t count(LogLevel level) const { return m_counts[static_cast<int>(level)]; }
  void reset_counts();

  ~Log();

private:
  Log() = default;
  LogLevel m_console_level = LogLevel::WARNING;
  LogLevel m_file_level = LogLevel::DEBUG;
  std::FILE* m_file = nullptr;
  uint64_t m_counts[4] = {};
};

template <typename... Args>
void log_debug(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
  Log::get().write(LogLevel::DEBUG, component, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void log_info(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
  Log::get().write(LogLevel::INFO, component, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void log_warning(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
  Log::get().write(LogLevel::WARNING, component, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void log_error(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
  Log::get().write(LogLevel::ERROR, component, fmt::format(f, std::forward<Args>(args)...));
}

} // namespace vp
