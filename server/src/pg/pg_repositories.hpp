#pragma once
// The PostgreSQL repositories on one pool, owned: the twin of SqliteRepositories
// (repositories.hpp), and the PostgreSQL StorageStatus.

#include <memory>

#include "pg/pg_pool.hpp"
#include "repositories.hpp"

namespace vvt::server::pg {

// /health and /metrics on PostgreSQL. schema_version is the one found at start (as on SQLite);
// the figures report pg_database_size. The SQLite-only figures (log bytes, checkpoints) are 0:
// the write-ahead log belongs to the whole PostgreSQL server and its checkpoints are its own.
std::unique_ptr<StorageStatus> make_pg_storage_status(PgPool& pool, int schema_version);

class PgRepositories {
 public:
  // crash_before_idempotent_commit: the test hook of make_pg_idempotency_repository.
  PgRepositories(PgPool& pool, int schema_version, bool crash_before_idempotent_commit);
  Repositories& get() { return view_; }

 private:
  std::unique_ptr<StorageStatus> status_;
  std::unique_ptr<UnitOfWork> transaction_;
  std::unique_ptr<TokenRepository> tokens_;
  std::unique_ptr<BenchRepository> benches_;
  std::unique_ptr<ExperimentRepository> experiments_;
  std::unique_ptr<ModelRepository> models_;
  std::unique_ptr<FamilyRepository> families_;
  std::unique_ptr<ControllerRepository> controllers_;
  std::unique_ptr<JobRepository> jobs_;
  std::unique_ptr<AgentRepository> agents_;
  std::unique_ptr<CampaignRepository> campaigns_;
  std::unique_ptr<IdempotencyRepository> idempotency_;
  Repositories view_;
};

}  // namespace vvt::server::pg
