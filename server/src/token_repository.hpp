#pragma once
// Storage of API tokens: only a secret's SHA-256 is kept. An interface free of SQLite types; each
// call is one transaction.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "paged.hpp"
#include "store.hpp"

namespace vvt::server {

struct TokenRecord {
  std::int64_t id = 0;
  std::string name;
  std::string role;  // viewer | operator | admin
  std::string created_at;
  std::optional<std::string> revoked_at;
};

class TokenRepository {
 public:
  virtual ~TokenRepository() = default;

  virtual TokenRecord create(const std::string& name, const std::string& role,
                             const std::string& hash) = 0;
  virtual Paged<TokenRecord> list(std::int64_t limit, std::int64_t offset) = 0;
  virtual std::optional<TokenRecord> get(std::int64_t id) = 0;
  enum class Revoke { revoked, not_found, already_revoked };
  virtual Revoke revoke(std::int64_t id) = 0;
  // The token with this hash unless it is revoked.
  virtual std::optional<TokenRecord> active_by_hash(const std::string& hash) = 0;
};

std::unique_ptr<TokenRepository> make_sqlite_token_repository(Store& store);

}  // namespace vvt::server
