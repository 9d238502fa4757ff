#include "auth.hpp"

#include <openssl/evp.h>
#include <openssl/rand.h>

#include <stdexcept>

#include "problem.hpp"

namespace vvt::server {

namespace {

std::string to_hex(const unsigned char* data, size_t n) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out(2 * n, '0');
  for (size_t i = 0; i < n; ++i) {
    out[2 * i] = kDigits[data[i] >> 4];
    out[2 * i + 1] = kDigits[data[i] & 0xf];
  }
  return out;
}

// Constant-time comparison of two equal-length hex digests.
bool digest_equal(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  }
  return diff == 0;
}

}  // namespace

std::string sha256_hex(const std::string& data) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(data.data(), data.size(), digest, &length, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("SHA-256 failed");
  }
  return to_hex(digest, length);
}

std::string generate_token_secret() {
  unsigned char bytes[32];
  if (RAND_bytes(bytes, sizeof bytes) != 1) throw std::runtime_error("no secure randomness");
  return "vvt_" + to_hex(bytes, sizeof bytes);
}

Auth::Auth(TokenRepository& tokens, const std::string& admin_token) : tokens_(tokens) {
  if (!admin_token.empty()) admin_hash_ = sha256_hex(admin_token);
}

Principal Auth::authenticate(const std::string& header) {
  if (header.empty()) throw unauthorized("missing Authorization: Bearer <token>");
  static constexpr std::string_view kScheme = "Bearer ";
  if (header.size() <= kScheme.size() || header.compare(0, kScheme.size(), kScheme) != 0) {
    throw unauthorized("the Authorization header must be 'Bearer <token>'");
  }
  const std::string secret = header.substr(kScheme.size());
  if (secret.size() > 256) throw unauthorized("unknown or revoked token");
  const std::string hash = sha256_hex(secret);
  if (!admin_hash_.empty() && digest_equal(hash, admin_hash_)) {
    return Principal{Role::admin, 0, "bootstrap-admin"};
  }
  {
    std::lock_guard lock(mutex_);
    const auto it = cache_.find(hash);
    if (it != cache_.end() &&
        std::chrono::steady_clock::now() - it->second.verified_at < kTokenCacheTtl) {
      return it->second.principal;
    }
  }
  // Aged from before the lookup: a revocation committed during it counts.
  const auto looked_up = std::chrono::steady_clock::now();
  std::optional<Principal> principal;
  if (const auto token = tokens_.active_by_hash(hash)) {
    principal = Principal{role_from_name(token->role), token->id, token->name};
  }
  if (!principal || principal->role == Role::none) throw unauthorized("unknown or revoked token");
  std::lock_guard lock(mutex_);
  if (cache_.size() > 10000) cache_.clear();  // bounded: unknown growth never exhausts memory
  cache_[hash] = Cached{*principal, looked_up};
  return *principal;
}

void Auth::authorize(const Principal& principal, Role required) {
  if (static_cast<int>(principal.role) < static_cast<int>(required)) {
    throw forbidden("this needs the " + role_name(required) + " role; the token has " +
                    role_name(principal.role));
  }
}

void Auth::forget_cached_tokens() {
  std::lock_guard lock(mutex_);
  cache_.clear();
}

}  // namespace vvt::server
