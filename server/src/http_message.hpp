#pragma once
// Transport-neutral HTTP request and response: the router and every handler work on these, so they
// are testable without sockets. The Beast listener converts to and from them.

#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vvt::server {

struct Request {
  std::string method;                          // "GET", "POST", ...
  std::string target;                          // as received, with the query string
  std::string path;                            // percent-decoded path, without the query
  std::map<std::string, std::string> query;    // percent-decoded; a repeated key keeps the last
  std::map<std::string, std::string> headers;  // names lower-case
  std::string body;
  bool target_valid = true;  // false if the target could not be decoded (bad %-escape, NUL)
  // The client's X-Request-Id if it is 1..128 characters of [A-Za-z0-9._:-], else a new one:
  // echoed in the response, its problem body and the log line.
  std::string id;
  std::string client;  // the peer's address ("" when not over a socket, as in tests)

  // The header value, or "" if absent; name lower-case.
  std::string header(const std::string& name) const;
  // The media type of Content-Type without parameters, lower-case ("" if absent).
  std::string media_type() const;
};

struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
};

// Builds a request, splitting and decoding the target. Header names are lower-cased.
Request make_request(std::string method, std::string target, std::string body = "",
                     std::map<std::string, std::string> headers = {});

// A new request id: 16 hex digits from a per-process random stream.
std::string generate_request_id();
// True if `id` may be taken from a client's X-Request-Id header.
bool acceptable_request_id(std::string_view id);

// Decodes %XX escapes ('+' stays '+'); false on a malformed escape or an encoded NUL.
bool percent_decode(std::string_view in, std::string& out, bool plus_is_space);

}  // namespace vvt::server
