// spdlog and fmt are compiled into this file alone (header-only, so that the binaries need no
// more shared libraries); it is kept out of the unity batches and the precompiled header.
#define FMT_HEADER_ONLY 1
#include "log.hpp"

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace vvt::server {

namespace {

std::atomic<LogLevel> g_level{LogLevel::info};
std::atomic<LogFormat> g_format{LogFormat::text};

spdlog::level::level_enum spdlog_level(LogLevel level) {
  switch (level) {
    case LogLevel::debug:
      return spdlog::level::debug;
    case LogLevel::info:
      return spdlog::level::info;
    case LogLevel::warn:
      return spdlog::level::warn;
    case LogLevel::error:
      return spdlog::level::err;
    case LogLevel::off:
      break;
  }
  return spdlog::level::off;
}

const char* level_name(LogLevel level) {
  switch (level) {
    case LogLevel::debug:
      return "debug";
    case LogLevel::info:
      return "info";
    case LogLevel::warn:
      return "warn";
    case LogLevel::error:
      return "error";
    case LogLevel::off:
      break;
  }
  return "off";
}

std::string json_string(std::string_view text) {
  return nlohmann::json(std::string(text))
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

bool needs_quotes(std::string_view text) {
  if (text.empty()) return true;
  for (const char c : text) {
    if (c == ' ' || c == '"' || c == '=' || c == '\\' || static_cast<unsigned char>(c) < 0x20 ||
        c == 0x7f) {
      return true;
    }
  }
  return false;
}

void append_value(std::string& out, const LogField& field, LogFormat format) {
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::string_view>) {
          out +=
              format == LogFormat::json_lines || needs_quotes(v) ? json_string(v) : std::string(v);
        } else if constexpr (std::is_same_v<T, bool>) {
          out += v ? "true" : "false";
        } else if constexpr (std::is_same_v<T, double>) {
          // Six significant digits (a duration to the microsecond); %g is valid JSON.
          char buffer[32];
          std::snprintf(buffer, sizeof buffer, "%.6g", v);
          out += std::isfinite(v) ? std::string(buffer) : std::string("null");
        } else {
          out += std::to_string(v);
        }
      },
      field.value);
}

// A logger: its sink writes whole lines under a mutex, so lines from the
// I/O threads, the request pool and the job workers never interleave.
std::shared_ptr<spdlog::logger> make_logger(LogFormat format) {
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>("vvt-server", sink);
  logger->set_pattern(format == LogFormat::json_lines ? R"({"time":"%Y-%m-%dT%H:%M:%S.%eZ",%v})"
                                                      : "%Y-%m-%dT%H:%M:%S.%eZ %v",
                      spdlog::pattern_time_type::utc);
  logger->set_level(spdlog::level::trace);  // the level check is ours (log_enabled)
  logger->flush_on(spdlog::level::trace);   // a line is on stderr when log_event returns
  return logger;
}

// Replaced whole by configure_log; read by every line without a lock of its own.
std::atomic<std::shared_ptr<spdlog::logger>> g_logger{make_logger(LogFormat::text)};

}  // namespace

LogLevel parse_log_level(std::string_view text) {
  for (const auto level :
       {LogLevel::debug, LogLevel::info, LogLevel::warn, LogLevel::error, LogLevel::off}) {
    if (text == level_name(level)) return level;
  }
  throw std::invalid_argument("'" + std::string(text) +
                              "' is not a log level (debug, info, warn, error, off)");
}

LogFormat parse_log_format(std::string_view text) {
  if (text == "text") return LogFormat::text;
  if (text == "json") return LogFormat::json_lines;
  throw std::invalid_argument("'" + std::string(text) + "' is not a log format (text, json)");
}

void configure_log(LogLevel level, LogFormat format) {
  g_level = level;
  g_format = format;
  g_logger.store(make_logger(format));
}

bool log_enabled(LogLevel level) {
  const LogLevel threshold = g_level.load();
  return level != LogLevel::off && threshold != LogLevel::off &&
         static_cast<int>(level) >= static_cast<int>(threshold);
}

std::string format_log_fields(LogFormat format, std::string_view event,
                              std::initializer_list<LogField> fields) {
  std::string out;
  if (format == LogFormat::json_lines) {
    out += "\"event\":" + json_string(event);
    for (const auto& f : fields) {
      out += ',' + json_string(f.key) + ':';
      append_value(out, f, format);
    }
  } else {
    out += event;
    for (const auto& f : fields) {
      out += ' ';
      out += f.key;
      out += '=';
      append_value(out, f, format);
    }
  }
  return out;
}

void log_event(LogLevel level, std::string_view event, std::initializer_list<LogField> fields) {
  if (!log_enabled(level)) return;
  // The level is ours too (spdlog's names differ: "warning").
  const LogFormat format = g_format.load();
  const std::string line =
      (format == LogFormat::json_lines ? "\"level\":\"" + std::string(level_name(level)) + "\","
                                       : std::string(level_name(level)) + " ") +
      format_log_fields(format, event, fields);
  try {
    g_logger.load()->log(spdlog_level(level), "{}", line);
  } catch (...) {
    // A full disk or a closed stderr must not take a request down with it.
  }
}

}  // namespace vvt::server
