#include "log.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace vvt::server {
namespace {

TEST(LogFormat, TextIsKeyValueWithOnlyTheAwkwardValuesQuoted) {
  const std::string line = format_log_fields(LogFormat::text, "request",
                                             {{"method", "GET"},
                                              {"route", "/api/v1/jobs/{id}"},
                                              {"status", 404},
                                              {"ok", false},
                                              {"detail", "two words \"quoted\"\n"},
                                              {"empty", ""}});
  EXPECT_EQ(line,
            "request method=GET route=/api/v1/jobs/{id} status=404 ok=false "
            "detail=\"two words \\\"quoted\\\"\\n\" empty=\"\"");
}

TEST(LogFormat, JsonIsOneObjectBodyWhateverTheValues) {
  const std::string body = format_log_fields(LogFormat::json_lines, "request",
                                             {{"route", "/a\"b"},
                                              {"duration_ms", 1.5},
                                              {"bytes", std::int64_t{1} << 40},
                                              {"nan", std::nan("")},
                                              {"bad_utf8", "\xff\xfe"}});
  const auto j = nlohmann::json::parse("{" + body + "}");  // throws if it is not JSON
  EXPECT_EQ(j["event"], "request");
  EXPECT_EQ(j["route"], "/a\"b");
  EXPECT_DOUBLE_EQ(j["duration_ms"].get<double>(), 1.5);
  EXPECT_EQ(j["bytes"].get<std::int64_t>(), std::int64_t{1} << 40);
  EXPECT_TRUE(j["nan"].is_null());
  EXPECT_TRUE(j["bad_utf8"].is_string());
}

TEST(LogFormat, LevelsAndFormatsParseOrNameTheChoices) {
  EXPECT_EQ(parse_log_level("debug"), LogLevel::debug);
  EXPECT_EQ(parse_log_level("off"), LogLevel::off);
  EXPECT_EQ(parse_log_format("json"), LogFormat::json_lines);
  try {
    parse_log_level("verbose");
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("debug, info, warn, error, off"), std::string::npos);
  }
  EXPECT_THROW(parse_log_format("xml"), std::invalid_argument);
}

TEST(LogFormat, TheThresholdDecidesWhatIsWritten) {
  configure_log(LogLevel::warn, LogFormat::text);
  EXPECT_FALSE(log_enabled(LogLevel::info));
  EXPECT_TRUE(log_enabled(LogLevel::warn));
  EXPECT_TRUE(log_enabled(LogLevel::error));
  configure_log(LogLevel::off, LogFormat::text);
  EXPECT_FALSE(log_enabled(LogLevel::error));
  configure_log(LogLevel::info, LogFormat::text);
  EXPECT_TRUE(log_enabled(LogLevel::info));
  EXPECT_FALSE(log_enabled(LogLevel::debug));
  configure_log(LogLevel::warn, LogFormat::text);  // as server_test_support.hpp sets it
}

}  // namespace
}  // namespace vvt::server
