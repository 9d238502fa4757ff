// /api/v1/tokens: create (the secret is shown once), list, revoke. Admin only.

#include "app_context.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "resource_json.hpp"
#include "routes_common.hpp"

namespace vvt::server {

using nlohmann::json;

void add_token_routes(Router& router, AppContext& app) {
  router.add("POST", "/api/v1/tokens", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const json body = parse_json_object_body(ctx.request);
    ObjectReader in(body, "");
    const std::string name = in.required_string("name", 100);
    const std::string role = in.required_string("role", 20);
    in.done();
    if (name.empty()) throw unprocessable("name must not be empty", "name");
    if (role_from_name(role) == Role::none) {
      throw unprocessable("role must be viewer, operator or admin", "role");
    }
    const std::string secret = generate_token_secret();
    const TokenRecord token = app.repos.tokens.create(name, role, sha256_hex(secret));
    json out = token_json(token);
    out["token"] = secret;  // shown once
    return created_response(out, "/api/v1/tokens/" + std::to_string(token.id));
  });

  router.add("GET", "/api/v1/whoami", Role::viewer, [](RouteContext& ctx) {
    check_query(ctx.request, {});
    return json_response(200, {{"token_id", ctx.principal.token_id},
                               {"name", ctx.principal.name},
                               {"role", role_name(ctx.principal.role)}});
  });

  router.add("GET", "/api/v1/tokens", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset"});
    const Page page = parse_page(ctx.request);
    const auto tokens = app.repos.tokens.list(page.limit, page.offset);
    return json_response(200, paged_json(tokens, token_json, page, ctx.request));
  });

  router.add("GET", "/api/v1/tokens/{id}", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    return json_response(200, token_json(found(app.repos.tokens.get(id), "token", id)));
  });

  router.add("DELETE", "/api/v1/tokens/{id}", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    switch (app.repos.tokens.revoke(id)) {
      case TokenRepository::Revoke::not_found:
        throw not_found_problem("token", id);
      case TokenRepository::Revoke::already_revoked:
        throw conflict("token " + std::to_string(id) + " is already revoked");
      case TokenRepository::Revoke::revoked:
        break;
    }
    app.auth.forget_cached_tokens();
    return no_content();
  });
}

}  // namespace vvt::server
