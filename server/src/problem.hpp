#pragma once
// Errors as application/problem+json (RFC 9457). Handlers throw Problem; the application turns it
// into a response. "field" (an extension member) names the offending input, e.g. "params.order" or
// "line 12: y".

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "http_message.hpp"

namespace vvt::server {

class Problem : public std::runtime_error {
 public:
  Problem(int status, std::string type_slug, std::string title, std::string detail,
          std::string field = "")
      : std::runtime_error(detail),
        status_(status),
        slug_(std::move(type_slug)),
        title_(std::move(title)),
        field_(std::move(field)) {}

  int status() const { return status_; }
  const std::string& slug() const { return slug_; }
  const std::string& title() const { return title_; }
  const std::string& field() const { return field_; }
  std::vector<std::pair<std::string, std::string>> headers;  // e.g. WWW-Authenticate, Allow

 private:
  int status_;
  std::string slug_;
  std::string title_;
  std::string field_;
};

// The problem type URI for a slug: "https://vvtlab.dev/problems/<slug>".
std::string problem_type(const std::string& slug);

// The RFC 9457 body of `problem` for `request`: its path as "instance", its id as "request_id".
Response problem_response(const Problem& problem, const Request& request);

// 400: syntax or schema (malformed JSON, wrong type, unknown or missing field, bad query
// parameter).
Problem bad_request(const std::string& detail, const std::string& field = "");
// 422: well-formed but semantically invalid (unstable design problem, no excitation, ...).
Problem unprocessable(const std::string& detail, const std::string& field = "");
Problem not_found(const std::string& detail);
Problem no_route(const std::string& path);
Problem method_not_allowed(const std::string& method, const std::string& allow);
Problem conflict(const std::string& detail, const std::string& field = "");
Problem unauthorized(const std::string& detail);
Problem forbidden(const std::string& detail);
Problem payload_too_large(const std::string& detail);
// 413 for a body (of `length` bytes, when the header said so) over a route's limit.
Problem body_over_limit(std::int64_t limit_bytes, std::int64_t length = -1);
Problem unsupported_media_type(const std::string& detail, const std::string& expected);

}  // namespace vvt::server
