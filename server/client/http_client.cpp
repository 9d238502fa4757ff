#include "http_client.hpp"

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cctype>
#include <optional>

namespace vvt::client {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

std::string HttpResponse::header(const std::string& name) const {
  auto it = headers.find(name);
  return it == headers.end() ? std::string() : it->second;
}

nlohmann::json HttpResponse::json() const {
  auto j = nlohmann::json::parse(body, nullptr, false);
  if (j.is_discarded())
    throw ClientError("the response (HTTP " + std::to_string(status) + ") is not JSON");
  return j;
}

struct HttpClient::Connection {
  asio::io_context ioc;
  std::optional<beast::tcp_stream> stream;
  beast::flat_buffer buffer;
};

HttpClient::HttpClient(const std::string& base_url, std::string token,
                       std::chrono::milliseconds timeout)
    : token_(std::move(token)), timeout_(timeout), connection_(std::make_unique<Connection>()) {
  const std::string scheme = "http://";
  if (base_url.rfind(scheme, 0) != 0) {
    throw ClientError("server URL must start with http:// (got '" + base_url + "')");
  }
  std::string rest = base_url.substr(scheme.size());
  if (auto slash = rest.find('/'); slash != std::string::npos) {
    prefix_ = rest.substr(slash);
    rest.resize(slash);
    while (!prefix_.empty() && prefix_.back() == '/') prefix_.pop_back();
  }
  if (auto colon = rest.rfind(':'); colon != std::string::npos) {
    host_ = rest.substr(0, colon);
    port_ = rest.substr(colon + 1);
  } else {
    host_ = rest;
    port_ = "80";
  }
  if (host_.empty() || port_.empty()) throw ClientError("bad server URL '" + base_url + "'");
}

HttpClient::~HttpClient() = default;

HttpResponse HttpClient::request(const std::string& method, const std::string& target,
                                 const std::string& body, const std::string& content_type,
                                 const std::map<std::string, std::string>& headers) {
  http::request<http::string_body> req{http::string_to_verb(method), prefix_ + target, 11};
  if (req.method() == http::verb::unknown) req.method_string(method);
  req.set(http::field::host, host_);
  req.set(http::field::user_agent, "vvt-http-client");
  if (!token_.empty()) req.set(http::field::authorization, "Bearer " + token_);
  if (!content_type.empty()) req.set(http::field::content_type, content_type);
  for (const auto& [name, value] : headers) req.set(name, value);
  req.body() = body;
  req.keep_alive(true);
  req.prepare_payload();

  auto& c = *connection_;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool reused = c.stream.has_value();
    try {
      if (!c.stream) {
        tcp::resolver resolver(c.ioc);
        c.stream.emplace(c.ioc);
        c.stream->expires_after(timeout_);
        c.stream->connect(resolver.resolve(host_, port_));
        c.buffer.clear();
      }
      c.stream->expires_after(timeout_);
      http::write(*c.stream, req);
      http::response_parser<http::string_body> parser;
      parser.body_limit(boost::none);
      http::read(*c.stream, c.buffer, parser);
      auto& res = parser.get();
      HttpResponse out;
      out.status = static_cast<int>(res.result_int());
      for (const auto& field : res) {
        std::string name(field.name_string());
        std::transform(name.begin(), name.end(), name.begin(),
                       [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
        out.headers[name] = std::string(field.value());
      }
      out.body = std::move(res.body());
      if (!res.keep_alive()) c.stream.reset();
      return out;
    } catch (const boost::system::system_error& e) {
      c.stream.reset();
      // A kept-alive connection the server closed meanwhile: retry once on a fresh one.
      if (reused && attempt == 0) continue;
      throw ClientError("HTTP " + method + " " + target + " to " + host_ + ":" + port_ +
                        " failed: " + e.code().message());
    }
  }
  throw ClientError("HTTP " + method + " " + target + " failed");
}

std::string url_encode(const std::string& value) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : value) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  return out;
}

}  // namespace vvt::client
