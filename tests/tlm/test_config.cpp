#include "tlm/config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <limits>
#include <unistd.h>

using nlohmann::json;
using ::testing::HasSubstr;

namespace {

/// The message of the ConfigError that `f` throws ("" if it throws none).
template <typename F>
std::string config_error(F&& f) {
  try {
    f();
  } catch (const vp::ConfigError& e) {
    return e.what();
  }
  return "";
}

/// A file in the test temp dir, removed when the test ends.
class TempFile {
public:
  TempFile(const std::string& name, const std::string& contents)
      : m_path(::testing::TempDir() + "grug_config_" + std::to_string(::getpid()) + "_" + name) {
    std::ofstream(m_path, std::ios::binary) << contents;
  }
  ~TempFile() { std::remove(m_path.c_str()); }
  const std::string& path() const { return m_path; }

private:
  std::string m_path;
};

/// The value `text` given by --set, read as T.
template <typename T>
T set_and_get(const std::string& text, T default_value = T{}) {
  vp::Config c;
  c.set_from_string("k=" + text);
  return c.get<T>("k", default_value, "test key");
}

template <typename T>
std::string set_error(const std::string& text, T default_value = T{}) {
  return config_error([&] { set_and_get<T>(text, default_value); });
}

/// The value `j` given in a JSON object, read as T.
template <typename T>
T json_and_get(const json& j, T default_value = T{}) {
  vp::Config c;
  c.load_json({{"k", j}}, "test");
  return c.get<T>("k", default_value, "test key");
}

template <typename T>
std::string json_error(const json& j, T default_value = T{}) {
  return config_error([&] { json_and_get<T>(j, default_value); });
}

} // namespace

TEST(Config, DefaultsWhenNothingIsGiven) {
  vp::Config c;
  EXPECT_EQ(c.get<bool>("a.flag", true, "A flag"), true);
  EXPECT_EQ(c.get<int64_t>("a.offset", -7, "An offset"), -7);
  EXPECT_EQ(c.get<uint64_t>("a.size", 1ull << 40, "A size"), 1ull << 40);
  EXPECT_EQ(c.get<uint32_t>("a.count", 8u, "A count"), 8u);
  EXPECT_EQ(c.get<int>("a.level", 3, "A level"), 3);
  EXPECT_EQ(c.get<double>("clock.period_ns", 1.0, "Clock period"), 1.0);
  EXPECT_EQ(c.get<std::string>("a.name", "x", "A name"), "x");
  EXPECT_EQ(c.get("a.literal", "lit", "A string literal default"), "lit");
  EXPECT_EQ(c.get_enum("a.policy", "fcfs", {"fcfs", "round_robin"}, "Policy"), "fcfs");
  EXPECT_TRUE(c.is_declared("a.flag"));
  EXPECT_FALSE(c.is_given("a.flag"));
  EXPECT_NO_THROW(c.check_unused());
}

TEST(Config, BoolValues) {
  EXPECT_TRUE(set_and_get<bool>("true"));
  EXPECT_TRUE(set_and_get<bool>("1"));
  EXPECT_FALSE(set_and_get<bool>("false", true));
  EXPECT_FALSE(set_and_get<bool>("0", true));
  EXPECT_TRUE(json_and_get<bool>(true));
  EXPECT_TRUE(json_and_get<bool>("true")); // JSON strings parse like --set text
  EXPECT_EQ(
      set_error<bool>("yes"),
      "config key 'k' (--set): invalid value 'yes' for type bool: expected true, false, 1 or 0");
  EXPECT_EQ(json_error<bool>(1),
            "config key 'k' (test): invalid value 1 for type bool: expected true or false, got an "
            "integer");
}

TEST(Config, SignedIntegerValues) {
  EXPECT_EQ(set_and_get<int64_t>("-5"), -5);
  EXPECT_EQ(set_and_get<int64_t>("+5"), 5);
  EXPECT_EQ(set_and_get<int64_t>(" 42 "), 42);
  EXPECT_EQ(set_and_get<int64_t>("0x10"), 16);
  EXPECT_EQ(set_and_get<int64_t>("-0x10"), -16);
  EXPECT_EQ(set_and_get<int64_t>("-9223372036854775808"), std::numeric_limits<int64_t>::min());
  EXPECT_EQ(set_and_get<int64_t>("9223372036854775807"), std::numeric_limits<int64_t>::max());
  EXPECT_EQ(set_and_get<int32_t>("-2147483648"), std::numeric_limits<int32_t>::min());
  EXPECT_EQ(json_and_get<int64_t>(-3), -3);
  EXPECT_EQ(json_and_get<int64_t>(4.0), 4); // an integral float is an integer
  EXPECT_EQ(json_and_get<int64_t>(1e6), 1000000);
  EXPECT_EQ(json_and_get<int64_t>("0x20"), 32);
  EXPECT_EQ(set_error<int64_t>("abc"), "config key 'k' (--set): invalid value 'abc' for type "
                                       "int64: not an integer (decimal or 0x hexadecimal)");
  EXPECT_THAT(set_error<int64_t>("1.5"), HasSubstr("invalid value '1.5' for type int64"));
  EXPECT_THAT(set_error<int64_t>(""), HasSubstr("invalid value '' for type int64"));
  EXPECT_THAT(set_error<int64_t>("0x"), HasSubstr("not an integer"));
  EXPECT_THAT(set_error<int64_t>("12abc"), HasSubstr("not an integer"));
  EXPECT_THAT(set_error<int64_t>("--1"), HasSubstr("not an integer"));
  EXPECT_EQ(json_error<int64_t>(1.5),
            "config key 'k' (test): invalid value 1.5 for type int64: not an integer");
  EXPECT_THAT(json_error<int64_t>(true), HasSubstr("expected an integer, got a boolean"));
  EXPECT_THAT(json_error<int64_t>(json::array({1})),
              HasSubstr("expected an integer, got an array"));
  EXPECT_EQ(set_error<int64_t>("9223372036854775808"),
            "config key 'k' (--set): invalid value '9223372036854775808' for type int64: out of "
            "range [-9223372036854775808, 9223372036854775807]");
  EXPECT_THAT(set_error<int64_t>("-9223372036854775809"), HasSubstr("out of range"));
  EXPECT_THAT(set_error<int64_t>("99999999999999999999999"), HasSubstr("out of range"));
  EXPECT_THAT(set_error<int32_t>("2147483648"),
              HasSubstr("for type int32: out of range [-2147483648, 2147483647]"));
  EXPECT_THAT(json_error<int32_t>(-2147483649LL), HasSubstr("out of range"));
  EXPECT_THAT(json_error<int64_t>(1e19), HasSubstr("out of range"));
  EXPECT_THAT(json_error<int16_t>(40000), HasSubstr("for type int16: out of range"));
}

TEST(Config, UnsignedIntegerValues) {
  EXPECT_EQ(set_and_get<uint64_t>("18446744073709551615"), std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(set_and_get<uint64_t>("0x80000000"), 0x80000000u);
  EXPECT_EQ(set_and_get<uint64_t>("-0"), 0u);
  EXPECT_EQ(set_and_get<uint32_t>("4294967295"), 4294967295u);
  EXPECT_EQ(json_and_get<uint64_t>(18446744073709551615ull), std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(json_and_get<uint64_t>("0x90000000"), 0x90000000u);
  EXPECT_EQ(set_error<uint64_t>("-1"),
            "config key 'k' (--set): invalid value '-1' for type uint64: out of range [0, "
            "18446744073709551615]");
  EXPECT_EQ(json_error<uint64_t>(-5),
            "config key 'k' (test): invalid value -5 for type uint64: out of range [0, "
            "18446744073709551615]");
  EXPECT_THAT(set_error<uint64_t>("18446744073709551616"), HasSubstr("out of range"));
  EXPECT_THAT(set_error<uint32_t>("4294967296"),
              HasSubstr("for type uint32: out of range [0, 4294967295]"));
  EXPECT_THAT(set_error<uint16_t>("0x10000"),
              HasSubstr("for type uint16: out of range [0, 65535]"));
  EXPECT_THAT(json_error<uint64_t>(2.5), HasSubstr("not an integer"));
  EXPECT_THAT(json_error<uint64_t>(-1.0), HasSubstr("out of range"));
  EXPECT_THAT(json_error<uint64_t>(2e19), HasSubstr("out of range"));
  EXPECT_THAT(json_error<uint32_t>("abc"), HasSubstr("invalid value \"abc\" for type uint32"));
}

// A ranged integer key: its bounds are inclusive, a value outside them names the key and them.
TEST(Config, IntegerKeysInARange) {
  const auto get = [](const std::string& text) {
    vp::Config c;
    c.set_from_string("k=" + text);
    return c.get_in_range<uint32_t>("k", 5, 1, 1000, "d");
  };
  EXPECT_EQ(get("1"), 1u);
  EXPECT_EQ(get("1000"), 1000u);
  EXPECT_EQ(config_error([&] { get("0"); }), "config key 'k' = 0 is outside 1..1000");
  EXPECT_EQ(config_error([&] { get("1001"); }), "config key 'k' = 1001 is outside 1..1000");
  vp::Config c;
  EXPECT_EQ(c.get_in_range<int32_t>("k", -3, -5, 5, "d"), -3); // the default, not given
}

TEST(Config, DoubleValues) {
  EXPECT_DOUBLE_EQ(set_and_get<double>("1e-3"), 1e-3);
  EXPECT_DOUBLE_EQ(set_and_get<double>("-2.5"), -2.5);
  EXPECT_DOUBLE_EQ(set_and_get<double>("3"), 3.0);
  EXPECT_DOUBLE_EQ(json_and_get<double>(3), 3.0);
  EXPECT_DOUBLE_EQ(json_and_get<double>(0.1), 0.1);
  EXPECT_DOUBLE_EQ(json_and_get<double>("2.5"), 2.5);
  EXPECT_EQ(set_error<double>("abc"),
            "config key 'k' (--set): invalid value 'abc' for type double: not a number");
  EXPECT_THAT(set_error<double>("1.5x"), HasSubstr("not a number"));
  EXPECT_THAT(set_error<double>(""), HasSubstr("not a number"));
  EXPECT_THAT(set_error<double>("nan"), HasSubstr("must be finite"));
  EXPECT_THAT(set_error<double>("inf"), HasSubstr("must be finite"));
  EXPECT_THAT(set_error<double>("1e999"), HasSubstr("out of range"));
  EXPECT_THAT(json_error<double>(false), HasSubstr("expected a number, got a boolean"));
  EXPECT_THAT(config_error([] {
                vp::Config c;
                c.get<double>("k", std::numeric_limits<double>::infinity(), "Bad default");
              }),
              HasSubstr("config key 'k': default must be finite"));
}

TEST(Config, StringValues) {
  EXPECT_EQ(set_and_get<std::string>("hello world"), "hello world");
  EXPECT_EQ(set_and_get<std::string>("a=b"), "a=b"); // only the first '=' splits
  EXPECT_EQ(set_and_get<std::string>(""), "");
  EXPECT_EQ(set_and_get<std::string>(" padded "), " padded ");
  EXPECT_EQ(json_and_get<std::string>("scene.glb"), "scene.glb");
  EXPECT_EQ(json_error<std::string>(5),
            "config key 'k' (test): invalid value 5 for type string: expected a string, got an "
            "integer");
  EXPECT_THAT(json_error<std::string>(json::array({"a"})), HasSubstr("got an array"));
}

TEST(Config, EnumValues) {
  vp::Config c;
  c.set_from_string("memory.policy=round_robin");
  EXPECT_EQ(c.get_enum("memory.policy", "fcfs", {"fcfs", "round_robin"}, "Arbitration"),
            "round_robin");
  vp::Config bad;
  bad.set_from_string("memory.policy=lifo");
  EXPECT_EQ(config_error([&] {
              bad.get_enum("memory.policy", "fcfs", {"fcfs", "round_robin"}, "Arbitration");
            }),
            "config key 'memory.policy' (--set): invalid value 'lifo' for type enum: expected one "
            "of: fcfs, round_robin");
  EXPECT_THAT(config_error([] {
                vp::Config c2;
                c2.load_json({{"p", 3}}, "test");
                c2.get_enum("p", "a", {"a", "b"}, "P");
              }),
              HasSubstr("expected a string, got an integer"));
  EXPECT_EQ(config_error([] {
              vp::Config().get_enum("p", "c", {"a", "b"}, "P");
            }),
            "config key 'p': default 'c' is not one of: a, b");
  EXPECT_THAT(config_error([] { vp::Config().get_enum("p", "a", {}, "P"); }),
              HasSubstr("enum without allowed values"));
  EXPECT_THAT(config_error([] {
                vp::Config().get_enum("p", "a", {"a", "b", "a"}, "P");
              }),
              HasSubstr("allowed value 'a' is listed twice"));
  EXPECT_THAT(config_error([] {
                vp::Config c3;
                c3.get_enum("p", "a", {"a", "b"}, "P");
                c3.get_enum("p", "a", {"a", "c"}, "P");
              }),
              HasSubstr("declared twice with different types"));
}

TEST(Config, SetFromStringErrors) {
  vp::Config c;
  EXPECT_EQ(config_error([&] { c.set_from_string("memory.latency"); }),
            "--set 'memory.latency': expected key=value (e.g. memory.latency=100)");
  EXPECT_THAT(config_error([&] { c.set_from_string("=5"); }), HasSubstr("empty config key"));
  EXPECT_THAT(config_error([&] { c.set_from_string("memory..latency=5"); }),
              HasSubstr("invalid config key 'memory..latency'"));
  EXPECT_THAT(config_error([&] { c.set_from_string(".a=5"); }), HasSubstr("empty name"));
  EXPECT_THAT(config_error([&] { c.set_from_string("a.=5"); }), HasSubstr("empty name"));
  EXPECT_THAT(config_error([&] { c.set_from_string("a b=5"); }),
              HasSubstr("character ' ' is not allowed"));
  c.set_from_string(" memory.latency = 100");
  EXPECT_EQ(c.get<uint32_t>("memory.latency", 1, "Latency"), 100u);
}

// Found by fuzz_config: an invalid UTF-8 value was accepted and then made effective().dump()
// (config.json) throw nlohmann::json::type_error instead of a ConfigError.
TEST(Config, SetFromStringRefusesInvalidUtf8) {
  vp::Config c;
  EXPECT_EQ(config_error([&] { c.set_from_string("scene.path=a\xff.glb"); }),
            "--set scene.path=...: the value is not valid UTF-8");
  EXPECT_EQ(config_error([&] { c.set_from_string("scene.path=\xc3"); }),
            "--set scene.path=...: the value is not valid UTF-8");
  EXPECT_FALSE(c.is_given("scene.path"));
  c.set_from_string("scene.path=\xc3\xa9.glb");
  EXPECT_EQ(c.get("scene.path", "x", "Scene"), "\xc3\xa9.glb");
  EXPECT_NO_THROW((void)c.effective().dump());
}

// Found by fuzz_config: a number beyond double's range made nlohmann throw
// json::out_of_range, which escaped load_json_file as something other than a ConfigError.
TEST(Config, JsonNumberOutOfRangeIsAConfigError) {
  vp::Config c;
  TempFile huge("huge.json", "{\"run\": {\"max_cycles\": 1e3648}}");
  EXPECT_EQ(config_error([&] { c.load_json_file(huge.path()); }),
            "config file '" + huge.path() + "': malformed JSON: number overflow parsing '1e3648'");
  EXPECT_FALSE(c.is_given("run.max_cycles"));
}

TEST(Config, JsonTextIsLoadedLikeAFile) {
  vp::Config c;
  c.load_json_text("// comment\n{\"memory\": {\"latency\": 7}}", "inline.json");
  EXPECT_EQ(c.get<uint32_t>("memory.latency", 1, "Latency"), 7u);
  EXPECT_THAT(config_error([&] { c.load_json_text("{\"a\": 1, \"a\": 2}", "inline.json"); }),
              HasSubstr("config file 'inline.json': key 'a' appears twice"));
}

TEST(Config, SetBeforeDeclareIsCheckedAtDeclaration) {
  vp::Config c;
  c.set_from_string("memory.latency=abc");
  c.set_from_string("memory.modules=8");
  EXPECT_TRUE(c.is_given("memory.latency"));
  EXPECT_FALSE(c.is_declared("memory.latency"));
  EXPECT_EQ(c.get<uint32_t>("memory.modules", 1, "Modules"), 8u);
  EXPECT_EQ(config_error([&] { c.get<uint32_t>("memory.latency", 100, "Latency"); }),
            "config key 'memory.latency' (--set): invalid value 'abc' for type uint32: not an "
            "integer (decimal or 0x hexadecimal)");
  // The failed declaration did not take; a later valid value declares fine.
  EXPECT_FALSE(c.is_declared("memory.latency"));
  c.set_from_string("memory.latency=120");
  EXPECT_EQ(c.get<uint32_t>("memory.latency", 100, "Latency"), 120u);
}

TEST(Config, SetAfterDeclareIsCheckedAtOnce) {
  vp::Config c;
  EXPECT_EQ(c.get<uint32_t>("memory.latency", 100, "Latency"), 100u);
  EXPECT_THAT(config_error([&] { c.set_from_string("memory.latency=-1"); }),
              HasSubstr("config key 'memory.latency' (--set): invalid value '-1' for type uint32"));
  EXPECT_EQ(c.get<uint32_t>("memory.latency", 100, "Latency"), 100u); // unchanged
  c.set_from_string("memory.latency=7");
  EXPECT_EQ(c.get<uint32_t>("memory.latency", 100, "Latency"), 7u);
  EXPECT_EQ(c.effective()["memory"]["latency"], 7);
}

TEST(Config, DeclaredTwice) {
  vp::Config c;
  c.set_from_string("a.n=5");
  EXPECT_EQ(c.get<uint32_t>("a.n", 1, "N"), 5u);
  EXPECT_EQ(c.get<uint32_t>("a.n", 1, "N again, other words"), 5u); // same type and default
  EXPECT_EQ(config_error([&] { c.get<uint32_t>("a.n", 2, "N"); }),
            "config key 'a.n' is declared twice with different defaults (1 and 2)");
  EXPECT_EQ(config_error([&] { c.get<int64_t>("a.n", 1, "N"); }),
            "config key 'a.n' is declared twice with different types (uint32 and int64)");
  EXPECT_THAT(config_error([&] { c.get<uint64_t>("a.n", 1, "N"); }),
              HasSubstr("different types (uint32 and uint64)"));
  EXPECT_THAT(config_error([&] { c.get<std::string>("a.n", "1", "N"); }),
              HasSubstr("different types (uint32 and string)"));
  c.get<double>("a.x", 0.5, "X");
  EXPECT_DOUBLE_EQ(c.get<double>("a.x", 0.5, "X"), 0.5);
  EXPECT_THAT(config_error([&] { c.get<double>("a.x", 0.25, "X"); }),
              HasSubstr("different defaults (0.5 and 0.25)"));
}

TEST(Config, DeclarationErrors) {
  vp::Config c;
  EXPECT_EQ(config_error([&] { c.get<int>("a.b", 1, ""); }),
            "config key 'a.b' is declared without a description");
  EXPECT_THAT(config_error([&] { c.get<int>("a..b", 1, "x"); }), HasSubstr("invalid config key"));
  EXPECT_THAT(config_error([&] { c.get<int>("a/b", 1, "x"); }),
              HasSubstr("character '/' is not allowed"));
  c.get<int>("memory.latency", 1, "Latency");
  EXPECT_EQ(config_error([&] { c.get<int>("memory", 1, "x"); }),
            "config key 'memory' conflicts with declared key 'memory.latency'");
  EXPECT_EQ(config_error([&] { c.get<int>("memory.latency.cycles", 1, "x"); }),
            "config key 'memory.latency.cycles' conflicts with declared key 'memory.latency'");
  EXPECT_NO_THROW(c.get<int>("memory.latency_ns", 1, "x")); // a longer name is no conflict
}

TEST(Config, JsonFileNestedAndFlat) {
  TempFile f("nested.json", R"({
    // comments are allowed
    "memory": { "latency": 120, "modules": 8, "policy": "round_robin" },
    "clock.period_ns": 0.5,
    /* a flat dotted key */
    "grug.hash.bits": "0x10",
    "cpu": { "trace": { "enabled": true } }
  })");
  vp::Config c;
  c.load_json_file(f.path());
  EXPECT_EQ(c.get<uint32_t>("memory.latency", 100, "Latency"), 120u);
  EXPECT_EQ(c.get<uint32_t>("memory.modules", 1, "Modules"), 8u);
  EXPECT_EQ(c.get_enum("memory.policy", "fcfs", {"fcfs", "round_robin"}, "Policy"), "round_robin");
  EXPECT_EQ(c.get<double>("clock.period_ns", 1.0, "Clock"), 0.5);
  EXPECT_EQ(c.get<uint32_t>("grug.hash.bits", 8, "Bits"), 16u);
  EXPECT_TRUE(c.get<bool>("cpu.trace.enabled", false, "Trace"));
  EXPECT_NO_THROW(c.check_unused());
  EXPECT_EQ(c.describe()["memory.latency"]["source"], "file '" + f.path() + "'");
}

TEST(Config, JsonFileErrors) {
  vp::Config c;
  EXPECT_EQ(config_error([&] { c.load_json_file("/nonexistent-dir/cfg.json"); }),
            "cannot read config file '/nonexistent-dir/cfg.json': No such file or directory");

  EXPECT_EQ(config_error([&] { c.load_json_file(::testing::TempDir()); }),
            "cannot read config file '" + ::testing::TempDir() + "': it is a directory");

  TempFile malformed("malformed.json", "{\n  \"a\": 1,\n  }\n");
  EXPECT_EQ(config_error([&] { c.load_json_file(malformed.path()); }),
            "config file '" + malformed.path() +
                "': malformed JSON at line 3, column 3 (byte 15): syntax error while parsing "
                "object key - unexpected '}'; expected string literal");

  TempFile truncated("truncated.json", "{\"a\": {\"b\": 1}");
  EXPECT_THAT(config_error([&] { c.load_json_file(truncated.path()); }),
              HasSubstr("malformed JSON at line 1, column 15"));

  TempFile empty("empty.json", "");
  EXPECT_THAT(config_error([&] { c.load_json_file(empty.path()); }),
              HasSubstr("malformed JSON at line 1, column 1"));

  TempFile array("array.json", "[1, 2]");
  EXPECT_EQ(config_error([&] { c.load_json_file(array.path()); }),
            "config file '" + array.path() +
                "': the top level must be a JSON object, got an array");

  TempFile twice("twice.json", R"({"a": {"b": 1, "b": 2}})");
  EXPECT_EQ(config_error([&] { c.load_json_file(twice.path()); }),
            "config file '" + twice.path() + "': key 'b' appears twice in one object");

  TempFile both("both.json", R"({"a.b": 1, "a": {"b": 2}})");
  EXPECT_EQ(config_error([&] { c.load_json_file(both.path()); }),
            "config key 'a.b' is given twice in file '" + both.path() +
                "' (nested and as a dotted key)");

  TempFile null_value("null.json", R"({"a": null})");
  EXPECT_EQ(config_error([&] { c.load_json_file(null_value.path()); }),
            "config key 'a' (file '" + null_value.path() + "'): null is not a value");

  TempFile bad_key("badkey.json", R"({"a": {"b c": 1}})");
  EXPECT_THAT(config_error([&] { c.load_json_file(bad_key.path()); }),
              HasSubstr("invalid config key 'a.b c' (file '" + bad_key.path() + "')"));
  EXPECT_TRUE(c.describe().empty());
}

TEST(Config, JsonFileWrongTypeNamesFileAndKey) {
  TempFile f("wrongtype.json", R"({"memory": {"latency": -5}})");
  vp::Config early;
  early.load_json_file(f.path()); // not declared yet: kept and checked at declaration
  EXPECT_EQ(config_error([&] { early.get<uint32_t>("memory.latency", 100, "Latency"); }),
            "config key 'memory.latency' (file '" + f.path() +
                "'): invalid value -5 for type uint32: out of range [0, 4294967295]");

  vp::Config late;
  late.get<uint32_t>("memory.latency", 100, "Latency");
  EXPECT_EQ(config_error([&] { late.load_json_file(f.path()); }),
            "config key 'memory.latency' (file '" + f.path() +
                "'): invalid value -5 for type uint32: out of range [0, 4294967295]");
}

TEST(Config, LoadIsAllOrNothing) {
  vp::Config c;
  c.get<uint32_t>("a.good", 1, "Good");
  c.get<uint32_t>("a.bad", 1, "Bad");
  EXPECT_THAT(config_error([&] {
                c.load_json({{"a", {{"good", 5}, {"bad", "x"}}}}, "test");
              }),
              HasSubstr("config key 'a.bad'"));
  EXPECT_EQ(c.get<uint32_t>("a.good", 1, "Good"), 1u);
  EXPECT_FALSE(c.is_given("a.good"));
}

TEST(Config, LaterSourcesOverrideEarlierOnes) {
  TempFile base("base.json", R"({"memory": {"latency": 50, "modules": 4}})");
  TempFile over("over.json", R"({"memory.latency": 60})");
  vp::Config c;
  c.load_json_file(base.path());
  c.load_json_file(over.path());
  c.set_from_string("memory.modules=16");
  EXPECT_EQ(c.get<uint32_t>("memory.latency", 100, "Latency"), 60u);
  EXPECT_EQ(c.get<uint32_t>("memory.modules", 1, "Modules"), 16u);
  EXPECT_EQ(c.describe()["memory.latency"]["source"], "file '" + over.path() + "'");
  EXPECT_EQ(c.describe()["memory.modules"]["source"], "--set");
}

TEST(Config, UnknownKeysSuggestTheNearestDeclaredKey) {
  vp::Config c;
  c.set_from_string("memory.latncy=5");
  c.load_json({{"clock", {{"period", 2}}}, {"zzzzzzzz", 1}}, "file 'x.json'");
  c.get<uint32_t>("memory.latency", 100, "Latency");
  c.get<double>("clock.period_ns", 1.0, "Clock period");
  c.get<uint32_t>("memory.modules", 8, "Modules");
  EXPECT_EQ(config_error([&] { c.check_unused(); }),
            "unknown config key 'clock.period' (did you mean 'clock.period_ns'?) [from file "
            "'x.json']\n"
            "unknown config key 'memory.latncy' (did you mean 'memory.latency'?) [from --set]\n"
            "unknown config key 'zzzzzzzz' [from file 'x.json']");
  // Declaring the keys makes them known (and type-checks them).
  c.get<uint32_t>("memory.latncy", 0, "A key with a typo in its name");
  c.get<double>("clock.period", 0.0, "Another");
  c.get<int>("zzzzzzzz", 0, "Z");
  EXPECT_NO_THROW(c.check_unused());
}

TEST(Config, UnknownKeyWithNothingDeclared) {
  vp::Config c;
  c.set_from_string("a=1");
  EXPECT_EQ(config_error([&] { c.check_unused(); }), "unknown config key 'a' [from --set]");
}

TEST(Config, EffectiveIsNestedAndDescribeIsFlat) {
  vp::Config c;
  c.set_from_string("memory.latency=120");
  c.get<uint32_t>("memory.latency", 100, "Access latency in cycles");
  c.get<uint32_t>("memory.modules", 8, "Interleaved modules");
  c.get<double>("clock.period_ns", 1.0, "Clock period");
  c.get_enum("memory.policy", "fcfs", {"fcfs", "round_robin"}, "Arbitration");
  const json expected = {
      {"clock", {{"period_ns", 1.0}}},
      {"memory", {{"latency", 120}, {"modules", 8}, {"policy", "fcfs"}}},
  };
  EXPECT_EQ(c.effective(), expected);
  const json d = c.describe();
  EXPECT_EQ(d["memory.latency"], json({{"type", "uint32"},
                                       {"default", 100},
                                       {"value", 120},
                                       {"source", "--set"},
                                       {"desc", "Access latency in cycles"}}));
  EXPECT_EQ(d["memory.policy"]["allowed"], json({"fcfs", "round_robin"}));
  EXPECT_EQ(d["clock.period_ns"]["source"], "default");
  EXPECT_EQ(d.size(), 4u);
}

TEST(Config, NumericKeySegmentsStayObjectKeys) {
  vp::Config c;
  c.get<uint32_t>("memory.0.latency", 10, "Module 0 latency");
  c.get<uint32_t>("memory.1.latency", 11, "Module 1 latency");
  const json e = c.effective();
  ASSERT_TRUE(e["memory"].is_object());
  EXPECT_EQ(e["memory"]["0"]["latency"], 10);
  EXPECT_EQ(e["memory"]["1"]["latency"], 11);
  vp::Config back;
  back.load_json(e, "effective");
  EXPECT_EQ(back.get<uint32_t>("memory.1.latency", 0, "Module 1 latency"), 11u);
}

TEST(Config, EffectiveConfigRoundTrips) {
  const auto declare_all = [](vp::Config& c) {
    c.get<bool>("sim.functional", false, "Functional mode");
    c.get<int64_t>("sim.offset", 0, "Signed offset");
    c.get<int64_t>("sim.min", 0, "Smallest int64");
    c.get<uint64_t>("sim.max", 0, "Largest uint64");
    c.get<uint64_t>("memory.base", 0x80000000u, "DRAM base");
    c.get<uint32_t>("memory.latency", 100, "Latency");
    c.get<double>("clock.period_ns", 1.0, "Clock period");
    c.get<double>("grug.epsilon", 1e-6, "Epsilon");
    c.get<std::string>("scene.path", "default.glb", "Scene");
    c.get_enum("memory.policy", "fcfs", {"fcfs", "round_robin"}, "Policy");
  };
  vp::Config first;
  first.set_from_string("sim.functional=true");
  first.set_from_string("sim.offset=-17");
  first.set_from_string("sim.min=-9223372036854775808");
  first.set_from_string("sim.max=18446744073709551615");
  first.set_from_string("clock.period_ns=0.1");
  first.set_from_string("grug.epsilon=3.0000000000000004e-7");
  first.set_from_string("scene.path=dir with spaces/\"quoted\" \xc3\xa9.glb");
  first.set_from_string("memory.policy=round_robin");
  declare_all(first);
  const TempFile saved("effective.json", "");
  first.write_effective(saved.path());

  vp::Config second;
  second.load_json_file(saved.path());
  declare_all(second);
  EXPECT_EQ(second.effective(), first.effective());
  EXPECT_NO_THROW(second.check_unused());
  EXPECT_EQ(second.get<double>("clock.period_ns", 1.0, "Clock period"), 0.1);
  EXPECT_EQ(second.get<double>("grug.epsilon", 1e-6, "Epsilon"), 3.0000000000000004e-7);
  EXPECT_EQ(second.get<int64_t>("sim.min", 0, "Smallest int64"),
            std::numeric_limits<int64_t>::min());
  // Values equal to the default round-trip too; the saved file now names their source.
  EXPECT_EQ(second.describe()["memory.latency"]["source"], "file '" + saved.path() + "'");
  EXPECT_EQ(config_error([&] { first.write_effective("/nonexistent-dir/config.json"); }),
            "cannot write config file '/nonexistent-dir/config.json': No such file or directory");
}

TEST(Config, WrittenProvenanceIsSkippedWhenLoadedBack) {
  vp::Config first;
  first.set_from_string("run.grid=128");
  first.get<uint32_t>("run.grid", 512, "Grid");
  const nlohmann::json prov = {{"version", "0.1.0"},
                               {"commit", "0123456789ab-dirty"},
                               {"build_type", "Release"},
                               {"binary", "grugsim"}};
  const TempFile saved("with_provenance.json", "");
  first.write_effective(saved.path(), prov);
  std::ifstream in(saved.path());
  const nlohmann::json written = nlohmann::json::parse(in);
  EXPECT_EQ(written["provenance"], prov);
  EXPECT_EQ(written["run"]["grid"], 128);

  // An old run's config.json loads as its configuration; the provenance is no key.
  vp::Config second;
  second.load_json_file(saved.path());
  EXPECT_EQ(second.get<uint32_t>("run.grid", 512, "Grid"), 128u);
  EXPECT_FALSE(second.is_given("provenance.version"));
  EXPECT_NO_THROW(second.check_unused());
  EXPECT_EQ(second.effective(), first.effective());
  // No provenance given: none written.
  first.write_effective(saved.path());
  std::ifstream again(saved.path());
  EXPECT_FALSE(nlohmann::json::parse(again).contains("provenance"));
  // Not an object: an unknown key as before; and no key may be declared under it.
  vp::Config third;
  third.load_json(nlohmann::json{{"provenance", "x"}}, "test");
  EXPECT_THAT(config_error([&] { third.check_unused(); }),
              ::testing::HasSubstr("unknown config key 'provenance'"));
  EXPECT_THAT(config_error([&] { third.get<std::string>("provenance.commit", "", "Commit"); }),
              ::testing::HasSubstr("reserved"));
}

TEST(Config, HelpTextListsKeysTypesDefaultsDescriptions) {
  vp::Config c;
  c.get<uint32_t>("memory.latency", 100, "Access latency in cycles");
  c.get_enum("memory.policy", "fcfs", {"fcfs", "round_robin"}, "Arbitration");
  c.get<std::string>("scene.path", "", "Scene file");
  EXPECT_EQ(c.help_text(),
            "key             type    default  description\n"
            "memory.latency  uint32  100      Access latency in cycles\n"
            "memory.policy   enum    \"fcfs\"   Arbitration (one of: fcfs, round_robin)\n"
            "scene.path      string  \"\"       Scene file\n");
}
