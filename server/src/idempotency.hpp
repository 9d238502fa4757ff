#pragma once
// Idempotency-Key (draft-ietf-httpapi-idempotency-key-header) on the POST routes that create
// resources: a client that did not get the answer to its POST (a timeout, a cut link) retries
// with the same key and gets the first answer again instead of a second resource. Keys are
// scoped to the caller's token and the route, and kept 24 h. Only 2xx answers are kept; a request
// that failed releases its key, so that a corrected retry may use it.
//   - same key, same request, done: the stored response, with Idempotent-Replayed: true;
//   - same key, still running: 409 with Retry-After;
//   - same key, different request (query, Content-Type or body): 422;
//   - a key that is empty, longer than 255 or not visible ASCII: 400.
// Field named in the problems: "Idempotency-Key".

#include <cstdint>
#include <functional>

#include "http_message.hpp"
#include "idempotency_repository.hpp"
#include "router.hpp"

namespace vvt::server {

struct IdempotencyPolicy {
  std::int64_t expiry_s = 24 * 3600;
  std::int64_t stale_s = 300;  // a claim without an answer after this long: its server died
};

// Runs `run` unless the request's Idempotency-Key says it ran before (see above).
Response respond_idempotently(IdempotencyRepository& repository, const IdempotencyPolicy& policy,
                              const Request& request, const Route& route,
                              const Principal& principal, const std::function<Response()>& run);

}  // namespace vvt::server
