// Fuzz target: the server's HTTP request path behind the socket, whole: target decoding
// (make_request), routing, authentication, the query, path and body readers, and the handlers,
// on a real SQLite file. The input is a request as text: "METHOD TARGET" on the first line, then
// "Name: value" header lines, an empty line and the body. Whatever comes in, Application::handle
// answers (it never throws), never with a 5xx, and a problem answer is RFC 9457 JSON naming the
// request id that its header carries.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "application.hpp"
#include "config.hpp"
#include "fuzz_check.hpp"
#include "log.hpp"

namespace {

std::filesystem::path g_dir;

vvt::server::Application& app() {
  static std::unique_ptr<vvt::server::Application> instance = [] {
    vvt::server::configure_log(vvt::server::LogLevel::off, vvt::server::LogFormat::text);
    g_dir =
        std::filesystem::temp_directory_path() / ("vvt-fuzz-http-" + std::to_string(::getpid()));
    std::filesystem::create_directories(g_dir / "web");
    std::atexit([] { std::filesystem::remove_all(g_dir); });
    vvt::server::ServerConfig config;
    config.db = (g_dir / "fuzz.db").string();
    config.web_root = (g_dir / "web").string();
    config.admin_token = "fuzz-admin-token-0123456789";  // the seeds use it
    return std::make_unique<vvt::server::Application>(config);
  }();
  return *instance;
}

vvt::server::Request parse(std::string_view text) {
  const auto line_end = [&](std::size_t from) {
    const auto n = text.find('\n', from);
    return n == std::string_view::npos ? text.size() : n;
  };
  auto strip_cr = [](std::string_view s) {
    return !s.empty() && s.back() == '\r' ? s.substr(0, s.size() - 1) : s;
  };
  std::size_t end = line_end(0);
  const std::string_view first = strip_cr(text.substr(0, end));
  const auto space = first.find(' ');
  const std::string method(first.substr(0, space));
  const std::string target(space == std::string_view::npos ? "/" : first.substr(space + 1));
  std::map<std::string, std::string> headers;
  std::size_t at = end + 1;
  while (at < text.size()) {
    end = line_end(at);
    const std::string_view line = strip_cr(text.substr(at, end - at));
    at = end + 1;
    if (line.empty()) break;
    const auto colon = line.find(':');
    if (colon == std::string_view::npos) continue;
    std::string_view value = line.substr(colon + 1);
    while (!value.empty() && value.front() == ' ') value.remove_prefix(1);
    headers[std::string(line.substr(0, colon))] = std::string(value);
  }
  std::string body(at < text.size() ? text.substr(at) : std::string_view());
  return vvt::server::make_request(method, target, std::move(body), std::move(headers));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > (1 << 16)) return 0;
  const vvt::server::Request request = parse(vvt::fuzz::as_text(data, size));
  const vvt::server::Response response = app().handle(request);
  VVT_FUZZ_CHECK(response.status >= 200 && response.status < 500);
  std::string id;
  for (const auto& [name, value] : response.headers) {
    if (name == "X-Request-Id") id = value;
  }
  VVT_FUZZ_CHECK(id == request.id && !id.empty());
  if (response.content_type == "application/problem+json" && request.method != "HEAD") {
    const auto body = nlohmann::json::parse(response.body, nullptr, false);
    VVT_FUZZ_CHECK(body.is_object());
    VVT_FUZZ_CHECK(body.value("status", 0) == response.status);
    VVT_FUZZ_CHECK(body.value("request_id", std::string()) == id);
  }
  return 0;
}
