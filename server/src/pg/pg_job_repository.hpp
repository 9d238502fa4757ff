#pragma once
// The PostgreSQL JobRepository: the same behaviour as the SQLite one (job_repository.hpp), for
// replicas that share one database. A claim locks the job's row with FOR UPDATE SKIP LOCKED, so
// that of replicas claiming at once exactly one gets it and none waits for another.

#include <memory>

#include "job_repository.hpp"
#include "pg/pg_pool.hpp"

namespace vvt::server::pg {

std::unique_ptr<JobRepository> make_pg_job_repository(PgPool& pool);

}  // namespace vvt::server::pg
