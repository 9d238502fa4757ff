#pragma once
// The PostgreSQL TokenRepository: the same behaviour as the SQLite one (token_repository.hpp).

#include <memory>

#include "pg/pg_pool.hpp"
#include "token_repository.hpp"

namespace vvt::server::pg {

std::unique_ptr<TokenRepository> make_pg_token_repository(PgPool& pool);

}  // namespace vvt::server::pg
