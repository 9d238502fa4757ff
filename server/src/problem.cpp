#include "problem.hpp"

#include <nlohmann/json.hpp>

namespace vvt::server {

std::string problem_type(const std::string& slug) {
  return "https://vvtlab.dev/problems/" + slug;
}

Response problem_response(const Problem& problem, const Request& request) {
  nlohmann::json body = {{"type", problem_type(problem.slug())},
                         {"title", problem.title()},
                         {"status", problem.status()},
                         {"detail", problem.what()},
                         {"instance", request.path},
                         {"request_id", request.id}};
  if (!problem.field().empty()) body["field"] = problem.field();
  Response r;
  r.status = problem.status();
  r.content_type = "application/problem+json";
  r.headers = problem.headers;
  r.body = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return r;
}

Problem bad_request(const std::string& detail, const std::string& field) {
  return Problem(400, "bad-request", "Bad request", detail, field);
}
Problem unprocessable(const std::string& detail, const std::string& field) {
  return Problem(422, "unprocessable", "Semantically invalid input", detail, field);
}
Problem not_found(const std::string& detail) {
  return Problem(404, "not-found", "Not found", detail);
}
Problem no_route(const std::string& path) {
  return Problem(404, "no-route", "No such path", "no resource at '" + path + "'");
}
Problem method_not_allowed(const std::string& method, const std::string& allow) {
  Problem p(405, "method-not-allowed", "Method not allowed",
            method + " is not allowed here; allowed: " + allow);
  p.headers.emplace_back("Allow", allow);
  return p;
}
Problem conflict(const std::string& detail, const std::string& field) {
  return Problem(409, "conflict", "Conflict", detail, field);
}
Problem unauthorized(const std::string& detail) {
  Problem p(401, "unauthorized", "Authentication required", detail, "Authorization");
  p.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"vvtlab\"");
  return p;
}
Problem forbidden(const std::string& detail) {
  return Problem(403, "forbidden", "Forbidden", detail, "Authorization");
}
Problem payload_too_large(const std::string& detail) {
  return Problem(413, "payload-too-large", "Payload too large", detail, "body");
}

Problem body_over_limit(std::int64_t limit_bytes, std::int64_t length) {
  const std::string body =
      length < 0 ? "the body" : "the body (" + std::to_string(length) + " bytes)";
  return payload_too_large(body + " exceeds this route's limit of " + std::to_string(limit_bytes) +
                           " bytes");
}
Problem unsupported_media_type(const std::string& detail, const std::string& expected) {
  Problem p(415, "unsupported-media-type", "Unsupported media type", detail, "Content-Type");
  p.headers.emplace_back("Accept-Post", expected);
  return p;
}

}  // namespace vvt::server
