#include "idempotency.hpp"

#include <algorithm>
#include <chrono>
#include <string>

#include "auth.hpp"
#include "problem.hpp"

namespace vvt::server {

namespace {

constexpr const char* kField = "Idempotency-Key";

// The key without the quotes of a Structured Fields string ("abc" or abc).
std::string parse_key(std::string value) {
  if (value.size() >= 2 && value.front() == '"' && value.back() == '"') {
    value = value.substr(1, value.size() - 2);
  }
  if (value.empty() || value.size() > 255) {
    throw bad_request("Idempotency-Key must have 1 to 255 characters", kField);
  }
  for (const unsigned char c : value) {
    if (c < 0x21 || c > 0x7e || c == '"' || c == '\\') {
      throw bad_request("Idempotency-Key must be visible ASCII without quotes or backslashes",
                        kField);
    }
  }
  return value;
}

std::string scope_of(const Principal& p, const Route& route) {
  const std::string who = p.token_id == 0 ? "admin" : "token:" + std::to_string(p.token_id);
  return who + " " + route.method + " " + route.pattern;
}

}  // namespace

Response respond_idempotently(IdempotencyRepository& repository, const IdempotencyPolicy& policy,
                              const Request& request, const Route& route,
                              const Principal& principal, const std::function<Response()>& run) {
  const auto header = request.headers.find("idempotency-key");
  if (header == request.headers.end()) return run();
  const std::string key = parse_key(header->second);
  const std::string scope = scope_of(principal, route);
  // The path is fixed by the route's captures and the scope; the rest of the request is hashed.
  const std::string query =
      request.target.substr(std::min(request.target.find('?'), request.target.size()));
  const std::string fingerprint =
      sha256_hex(request.path + "\n" + query + "\n" + request.media_type() + "\n" + request.body);
  const std::int64_t now = std::chrono::duration_cast<std::chrono::seconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  // One transaction: the claim, the request's own writes and its stored answer (see atomically).
  return repository.atomically([&](bool& commit) {
    auto claim = repository.claim(scope, key, fingerprint, now, policy.expiry_s, policy.stale_s);
    switch (claim.claim) {
      case IdempotencyRepository::Claim::replay: {
        Response r = std::move(*claim.response);
        r.headers.emplace_back("Idempotent-Replayed", "true");
        commit = true;  // the expiry clean-up of the claim
        return r;
      }
      case IdempotencyRepository::Claim::in_flight: {
        Problem p(409, "idempotency-key-in-use", "Request in progress",
                  "the first request with this Idempotency-Key is still running; retry later",
                  kField);
        p.headers.emplace_back("Retry-After", "1");
        throw p;
      }
      case IdempotencyRepository::Claim::mismatch:
        throw unprocessable("this Idempotency-Key was used for a different request", kField);
      case IdempotencyRepository::Claim::claimed:
        break;
    }
    Response response = run();
    // A refusal changes nothing: rolling back also forgets the claim, so a corrected retry may
    // use the key.
    if (response.status >= 200 && response.status < 300) {
      repository.complete(scope, key, response);
      commit = true;
    }
    return response;
  });
}

}  // namespace vvt::server
