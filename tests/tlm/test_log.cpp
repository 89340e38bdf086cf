#include "tlm/log.h"

#include <gtest/gtest.h>

TEST(Log, CountsLinesPerLevel) {
  auto& log = vp::Log::get();
  log.set_console_level(vp::LogLevel::ERROR);
  log.reset_counts();
  vp::log_warning("test", "first {}", 1);
  vp::log_warning("test", "second");
  vp::log_error("test", "third");
  EXPECT_EQ(log.count(vp::LogLevel::WARNING), 2u);
  EXPECT_EQ(log.count(vp::LogLevel::ERROR), 1u);
  EXPECT_EQ(log.count(vp::LogLevel::INFO), 0u);
}
