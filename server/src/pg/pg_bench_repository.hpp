#pragma once
// The PostgreSQL BenchRepository: the same behaviour as the SQLite one (bench_repository.hpp).

#include <memory>

#include "bench_repository.hpp"
#include "pg/pg_pool.hpp"

namespace vvt::server::pg {

std::unique_ptr<BenchRepository> make_pg_bench_repository(PgPool& pool);

}  // namespace vvt::server::pg
