#pragma once
// The PostgreSQL ControllerRepository: the same behaviour as the SQLite one
// (controller_repository.hpp).

#include <memory>

#include "controller_repository.hpp"
#include "pg/pg_pool.hpp"

namespace vvt::server::pg {

std::unique_ptr<ControllerRepository> make_pg_controller_repository(PgPool& pool);

}  // namespace vvt::server::pg
