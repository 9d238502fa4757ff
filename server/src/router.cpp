#include "router.hpp"

#include <stdexcept>
#include <string_view>

#include "problem.hpp"

namespace vvt::server {

std::string role_name(Role role) {
  switch (role) {
    case Role::viewer:
      return "viewer";
    case Role::operator_:
      return "operator";
    case Role::admin:
      return "admin";
    case Role::none:
      break;
  }
  return "none";
}

Role role_from_name(const std::string& name) {
  if (name == "viewer") return Role::viewer;
  if (name == "operator") return Role::operator_;
  if (name == "admin") return Role::admin;
  return Role::none;
}

void Router::add(std::string method, std::string pattern, Role required_role, Handler handler) {
  Route route;
  route.method = std::move(method);
  route.pattern = std::move(pattern);
  route.required_role = required_role;
  route.handler = std::move(handler);
  routes_.push_back(std::move(route));
}

void Router::add_offloaded(std::string method, std::string pattern, Role required_role,
                           Handler handler, BodyLimit body_limit) {
  add(std::move(method), std::move(pattern), required_role, std::move(handler));
  routes_.back().offload = true;
  routes_.back().body_limit = body_limit;
}

void Router::accept_idempotency_key(const std::string& method, const std::string& pattern) {
  for (auto& r : routes_) {
    if (r.method == method && r.pattern == pattern) {
      r.idempotency_key = true;
      return;
    }
  }
  throw std::logic_error("no route " + method + " " + pattern);
}

void Router::add_websocket(std::string pattern, Role required_role, std::string name) {
  add("GET", std::move(pattern), required_role, [](RouteContext& ctx) -> Response {
    // Reached only by a GET without an Upgrade header.
    Response r =
        problem_response(Problem(426, "upgrade-required", "Upgrade Required",
                                 "this endpoint is a WebSocket: send GET with Upgrade: websocket"),
                         ctx.request);
    r.headers.emplace_back("Upgrade", "websocket");
    return r;
  });
  routes_.back().websocket = std::move(name);
}

namespace {

// Matches path against pattern segment by segment, filling captures.
bool match_pattern(std::string_view pattern, std::string_view path,
                   std::map<std::string, std::string>& params) {
  params.clear();
  while (true) {
    if (pattern.empty() || path.empty()) return pattern.empty() && path.empty();
    if (pattern.front() != '/' || path.front() != '/') return false;
    pattern.remove_prefix(1);
    path.remove_prefix(1);
    const auto pe = pattern.find('/');
    const auto se = path.find('/');
    std::string_view pseg = pattern.substr(0, pe);
    std::string_view sseg = path.substr(0, se);
    if (pseg.size() >= 2 && pseg.front() == '{' && pseg.back() == '}') {
      if (sseg.empty()) return false;
      params.emplace(std::string(pseg.substr(1, pseg.size() - 2)), std::string(sseg));
    } else if (pseg != sseg) {
      return false;
    }
    pattern = pe == std::string_view::npos ? std::string_view() : pattern.substr(pe);
    path = se == std::string_view::npos ? std::string_view() : path.substr(se);
  }
}

}  // namespace

Router::Match Router::match(const std::string& method, const std::string& path) const {
  Match result;
  std::map<std::string, std::string> params;
  for (const auto& route : routes_) {
    if (!match_pattern(route.pattern, path, params)) continue;
    result.path_matched = true;
    if (route.method == method || (method == "HEAD" && route.method == "GET")) {
      if (!result.route) {
        result.route = &route;
        result.params = params;
      }
    }
    if (result.allowed.find(route.method) == std::string::npos) {
      if (!result.allowed.empty()) result.allowed += ", ";
      result.allowed += route.method;
    }
  }
  return result;
}

}  // namespace vvt::server
