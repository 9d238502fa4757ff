#pragma once
// Maps (method, path) to a handler. Patterns are paths whose segments may be "{name}" captures,
// e.g. "/api/v1/models/{id}". A path that matches no pattern is 404 (no-route); one that matches a
// pattern but not the method is 405 with Allow.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "http_message.hpp"

namespace vvt::server {

enum class Role { none = 0, viewer = 1, operator_ = 2, admin = 3 };  // ordered: admin may do all
std::string role_name(Role role);
// "viewer" | "operator" | "admin"; returns Role::none for anything else.
Role role_from_name(const std::string& name);

struct Principal {
  Role role = Role::none;
  std::int64_t token_id = 0;  // 0 for the bootstrap admin token
  std::string name;
};

struct RouteContext {
  const Request& request;
  std::map<std::string, std::string> params;  // captures of the pattern
  Principal principal;
};

using Handler = std::function<Response(RouteContext&)>;

// How large a request body a route accepts. The listener checks it after the header and before
// reading the body, so a refused request never costs more memory than its header.
enum class BodyLimit {
  document,  // a JSON document: kJsonBodyLimit
  bulk,      // an experiment upload: the server's --max-body-mb
};
inline constexpr std::int64_t kJsonBodyLimit = 1 << 20;

struct Route {
  std::string method;
  std::string pattern;
  Role required_role;  // Role::none: public
  Handler handler;
  // Parses a large body, serialises many samples or runs numerics: the listener runs it on its
  // compute pool so that the I/O threads keep answering other requests meanwhile.
  bool offload = false;
  BodyLimit body_limit = BodyLimit::document;
  // A WebSocket endpoint (GET with an Upgrade): the HTTP session hands the connection to the
  // endpoint registered under this name instead of calling `handler`. Empty for plain routes.
  std::string websocket;
  // A POST that creates a resource and honours Idempotency-Key (idempotency.hpp).
  bool idempotency_key = false;
};

class Router {
 public:
  void add(std::string method, std::string pattern, Role required_role, Handler handler);
  // Same, for a handler that must not run on an I/O thread (Route::offload).
  void add_offloaded(std::string method, std::string pattern, Role required_role, Handler handler,
                     BodyLimit body_limit = BodyLimit::document);

  struct Match {
    const Route* route = nullptr;  // null: no route (see allowed)
    std::map<std::string, std::string> params;
    std::string allowed;  // for 405: the methods of the matching pattern, comma separated
    bool path_matched = false;
  };
  // A WebSocket endpoint at `pattern` (GET), served by the listener's endpoint `name`. It
  // authenticates its peers itself when required_role is Role::none (agents: per-bench tokens).
  void add_websocket(std::string pattern, Role required_role, std::string name);

  // Marks an added route as honouring Idempotency-Key; throws std::logic_error if there is none.
  void accept_idempotency_key(const std::string& method, const std::string& pattern);

  Match match(const std::string& method, const std::string& path) const;

  const std::vector<Route>& routes() const { return routes_; }

 private:
  std::vector<Route> routes_;
};

}  // namespace vvt::server
