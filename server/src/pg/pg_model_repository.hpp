#pragma once
// The PostgreSQL ModelRepository: the same behaviour as the SQLite one (model_repository.hpp).

#include <memory>

#include "model_repository.hpp"
#include "pg/pg_pool.hpp"

namespace vvt::server::pg {

std::unique_ptr<ModelRepository> make_pg_model_repository(PgPool& pool);

}  // namespace vvt::server::pg
