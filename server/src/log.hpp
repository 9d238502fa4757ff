#pragma once
// The server's log on stderr: one line per event (a request, a job starting or ending, a failed
// authentication, an error), as text or as JSON, through spdlog. Callers pass fields, never
// secrets: a route is logged by its pattern, a caller by its token's name, not the token.

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <variant>

namespace vvt::server {

enum class LogLevel { debug, info, warn, error, off };
enum class LogFormat { text, json_lines };  // json_lines: one JSON object per line

// Throws std::invalid_argument for anything but debug|info|warn|error|off and text|json.
LogLevel parse_log_level(std::string_view text);
LogFormat parse_log_format(std::string_view text);

// Sets the level and format of every later line (info and text until called). Thread-safe.
void configure_log(LogLevel level, LogFormat format);
bool log_enabled(LogLevel level);

struct LogField {
  std::string_view key;
  std::variant<std::string_view, std::int64_t, double, bool> value;
  LogField(std::string_view k, std::string_view v) : key(k), value(v) {}
  LogField(std::string_view k, const std::string& v) : key(k), value(std::string_view(v)) {}
  LogField(std::string_view k, const char* v) : key(k), value(std::string_view(v)) {}
  LogField(std::string_view k, std::int64_t v) : key(k), value(v) {}
  LogField(std::string_view k, int v) : key(k), value(static_cast<std::int64_t>(v)) {}
  LogField(std::string_view k, double v) : key(k), value(v) {}
  LogField(std::string_view k, bool v) : key(k), value(v) {}
};

// text:  2026-12-25T02:41:07.123Z info request request_id=… method=GET status=200 …
// json:  {"time":"2026-12-25T02:41:07.123Z","level":"info","event":"request","request_id":…}
// Text values with spaces, quotes or control characters are quoted and escaped as JSON strings.
void log_event(LogLevel level, std::string_view event, std::initializer_list<LogField> fields);

// The line log_event writes, without time and level (for tests).
std::string format_log_fields(LogFormat format, std::string_view event,
                              std::initializer_list<LogField> fields);

}  // namespace vvt::server
