#pragma once
// The PostgreSQL ExperimentRepository: the same behaviour as the SQLite one
// (experiment_repository.hpp); the samples are bytea chunks (pg_sample_chunks.hpp).

#include <memory>

#include "experiment_repository.hpp"
#include "pg/pg_pool.hpp"

namespace vvt::server::pg {

std::unique_ptr<ExperimentRepository> make_pg_experiment_repository(PgPool& pool);

}  // namespace vvt::server::pg
