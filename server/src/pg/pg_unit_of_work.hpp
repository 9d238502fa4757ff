#pragma once
// The PostgreSQL UnitOfWork: fn's repository calls on this thread join one pool transaction.

#include <memory>

#include "pg/pg_pool.hpp"
#include "unit_of_work.hpp"

namespace vvt::server::pg {

std::unique_ptr<UnitOfWork> make_pg_unit_of_work(PgPool& pool);

}  // namespace vvt::server::pg
