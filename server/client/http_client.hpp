#pragma once
// A small synchronous HTTP/1.1 client for the vvt-server REST API (vvtctl online verbs, tests,
// benchmarks). One keep-alive connection, reopened when the server closed it. http:// only.

#include <chrono>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace vvt::client {

class ClientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct HttpResponse {
  int status = 0;
  std::map<std::string, std::string> headers;  // names lower-case
  std::string body;

  std::string header(const std::string& name) const;
  // Parses the body as JSON; ClientError if it is not JSON.
  nlohmann::json json() const;
  bool ok() const { return status >= 200 && status < 300; }
};

class HttpClient {
 public:
  // base_url: "http://host:port" (a trailing path prefix is allowed). token: bearer token or "".
  explicit HttpClient(const std::string& base_url, std::string token = "",
                      std::chrono::milliseconds timeout = std::chrono::seconds(60));
  ~HttpClient();
  HttpClient(const HttpClient&) = delete;
  HttpClient& operator=(const HttpClient&) = delete;

  // Throws ClientError on connection failure (never for an HTTP error status).
  HttpResponse request(const std::string& method, const std::string& target,
                       const std::string& body = "", const std::string& content_type = "",
                       const std::map<std::string, std::string>& headers = {});
  HttpResponse get(const std::string& target) { return request("GET", target); }
  HttpResponse del(const std::string& target) { return request("DELETE", target); }
  HttpResponse post_json(const std::string& target, const nlohmann::json& body) {
    return request("POST", target, body.dump(), "application/json");
  }
  HttpResponse put_json(const std::string& target, const nlohmann::json& body) {
    return request("PUT", target, body.dump(), "application/json");
  }
  HttpResponse post_csv(const std::string& target, const std::string& csv) {
    return request("POST", target, csv, "text/csv");
  }

  void set_token(std::string token) { token_ = std::move(token); }
  const std::string& host() const { return host_; }
  const std::string& port() const { return port_; }

 private:
  struct Connection;
  std::string host_, port_, prefix_, token_;
  std::chrono::milliseconds timeout_;
  std::unique_ptr<Connection> connection_;
};

// Percent-encodes a query parameter value.
std::string url_encode(const std::string& value);

}  // namespace vvt::client
