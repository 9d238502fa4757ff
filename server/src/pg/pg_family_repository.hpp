#pragma once
// The PostgreSQL FamilyRepository: the same behaviour as the SQLite one (family_repository.hpp).

#include <memory>

#include "family_repository.hpp"
#include "pg/pg_pool.hpp"

namespace vvt::server::pg {

std::unique_ptr<FamilyRepository> make_pg_family_repository(PgPool& pool);

}  // namespace vvt::server::pg
