#include "tlm/log.h"

#include <cstdio>

namespace vp {

namespace {
const char* level_name(LogLevel level) {
  switch (level) {
  case LogLevel::DEBUG:
    return "debug";
  case LogLevel::INFO:
    return "info";
  case LogLevel::WARNING:
    return "warning";
  case LogLevel::ERROR:
    return "error";
  }
  return "?";
}
} // namespace

Log& Log::get() {
  static Log log;
  return log;
}

Log::~Log() {
  if (m_file)
    std::fclose(m_file);
}

void Log::write(LogLevel level, std::string_view component, std::string_view message) {
  ++m_counts[static_cast<int>(level)];
  if (level >= m_console_level)
    fmt::print(stderr, "[{}] {}: {}\n", level_name(level), component, message);
  if (m_file && level >= m_file_level) {
    fmt::print(m_file, "[{}] {}: {}\n", level_name(level), component, message);
    std::fflush(m_file);
  }
}

bool Log::open_file(const std::string& path, LogLevel level) {
  if (m_file) {
    std::fclose(m_file);
    m_file = nullptr;
  }
  if (path.empty())
    return true;
  m_file = std::fopen(path.c_str(), "w");
  m_file_level = level;
  return m_file != nullptr;
}

void Log::reset_counts() {
  for (auto& c : m_counts)
    c = 0;
}

} // namespace vp
