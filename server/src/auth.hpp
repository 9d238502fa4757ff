#pragma once
// Bearer-token authentication. Secrets are random 256-bit values shown once at creation; only their
// SHA-256 is stored. The bootstrap admin token (--admin-token) is compared by hash, never stored.
// Verified tokens are cached in memory for kTokenCacheTtl: a revocation clears this replica's cache
// at once and reaches the others' (sharing the database) when their entry is re-validated.

#include <chrono>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "router.hpp"
#include "token_repository.hpp"

namespace vvt::server {

std::string sha256_hex(const std::string& data);
// "vvt_" followed by 64 hex digits of cryptographic randomness.
std::string generate_token_secret();

// Below 1 s, so that a token revoked through one replica is refused by every replica within 1 s.
inline constexpr std::chrono::milliseconds kTokenCacheTtl{500};

class Auth {
 public:
  Auth(TokenRepository& tokens, const std::string& admin_token);

  // Authenticates the Authorization header value ("Bearer <secret>"). Throws 401 if it is absent,
  // malformed, unknown or revoked.
  Principal authenticate(const std::string& authorization_header);
  // Throws 403 if the principal's role is below required.
  static void authorize(const Principal& principal, Role required);

  void forget_cached_tokens();

 private:
  TokenRepository& tokens_;
  std::string admin_hash_;  // empty: no bootstrap token
  std::mutex mutex_;
  struct Cached {
    Principal principal;
    std::chrono::steady_clock::time_point verified_at;
  };
  std::unordered_map<std::string, Cached> cache_;  // hash -> principal
};

}  // namespace vvt::server
