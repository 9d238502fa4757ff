#pragma once
// Storage of Idempotency-Key records (migration 0004): the first request with a key claims it,
// its response is kept, and a retry with the same key gets that response again. An interface
// free of SQLite types; each call is one transaction.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "http_message.hpp"
#include "store.hpp"

namespace vvt::server {

class IdempotencyRepository {
 public:
  virtual ~IdempotencyRepository() = default;

  enum class Claim {
    claimed,    // first use (or the previous use expired or was released): run the request
    replay,     // done before with the same request: `response` is what it answered
    in_flight,  // the first request with this key is still running
    mismatch,   // used before with a different request
  };
  struct ClaimResult {
    Claim claim = Claim::claimed;
    std::optional<Response> response;
  };
  // now_s: Unix seconds. Records older than expiry_s are dropped first; a claim still unfinished
  // after stale_s (its server died) may be taken again.
  virtual ClaimResult claim(const std::string& scope, const std::string& key,
                            const std::string& fingerprint, std::int64_t now_s,
                            std::int64_t expiry_s, std::int64_t stale_s) = 0;
  virtual void complete(const std::string& scope, const std::string& key,
                        const Response& response) = 0;
  // Runs fn, with everything it writes through any repository, as one transaction: committed if
  // fn sets `commit`, rolled back otherwise or if it throws. The claim, the resource a request
  // creates and its stored answer then commit together or not at all, so a crash in between
  // cannot leave a created resource that a retry with the same key would create again.
  virtual Response atomically(const std::function<Response(bool& commit)>& fn) = 0;
};

// crash_before_commit: test hook (VVT_TEST_CRASH_BEFORE_IDEMPOTENT_COMMIT) that ends the process
// where a crash between creating a resource and storing its answer would happen.
// A kept response as every backend stores it (its status in a column of its own): JSON text of
// the content type, headers and body.
std::string stored_response_text(const Response& response);
Response response_from_stored(int status, const std::string& text);

std::unique_ptr<IdempotencyRepository> make_sqlite_idempotency_repository(
    Store& store, bool crash_before_commit = false);

}  // namespace vvt::server
