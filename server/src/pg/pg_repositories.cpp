#include "pg/pg_repositories.hpp"

#include "pg/pg_agent_repository.hpp"
#include "pg/pg_bench_repository.hpp"
#include "pg/pg_campaign_repository.hpp"
#include "pg/pg_controller_repository.hpp"
#include "pg/pg_experiment_repository.hpp"
#include "pg/pg_family_repository.hpp"
#include "pg/pg_idempotency_repository.hpp"
#include "pg/pg_job_repository.hpp"
#include "pg/pg_model_repository.hpp"
#include "pg/pg_token_repository.hpp"
#include "pg/pg_unit_of_work.hpp"

namespace vvt::server::pg {

namespace {

class PgStorageStatus final : public StorageStatus {
 public:
  PgStorageStatus(PgPool& pool, int schema_version)
      : pool_(pool), schema_version_(schema_version) {}

  bool healthy() override {
    try {
      return pool_.transaction([](PgConnection& c) {
        return c.query("SELECT 1 FROM schema_migrations LIMIT 1").rows() == 1;
      });
    } catch (const PgError&) {
      return false;  // unreachable or dropped: /health says "unavailable"
    }
  }

  int schema_version() override { return schema_version_; }

  StorageFigures figures() override {
    StorageFigures f;  // log_bytes and the checkpoints stay 0 (see the header)
    try {
      f.database_bytes = pool_.transaction([](PgConnection& c) {
        return c.query("SELECT pg_database_size(current_database())").int64(0, 0);
      });
    } catch (const PgError&) {
      // /metrics still reports the jobs and requests while the database is away.
    }
    return f;
  }

 private:
  PgPool& pool_;
  int schema_version_;
};

}  // namespace

std::unique_ptr<StorageStatus> make_pg_storage_status(PgPool& pool, int schema_version) {
  return std::make_unique<PgStorageStatus>(pool, schema_version);
}

PgRepositories::PgRepositories(PgPool& pool, int schema_version,
                               bool crash_before_idempotent_commit)
    : status_(make_pg_storage_status(pool, schema_version)),
      transaction_(make_pg_unit_of_work(pool)),
      tokens_(make_pg_token_repository(pool)),
      benches_(make_pg_bench_repository(pool)),
      experiments_(make_pg_experiment_repository(pool)),
      models_(make_pg_model_repository(pool)),
      families_(make_pg_family_repository(pool)),
      controllers_(make_pg_controller_repository(pool)),
      jobs_(make_pg_job_repository(pool)),
      agents_(make_pg_agent_repository(pool)),
      campaigns_(make_pg_campaign_repository(pool)),
      idempotency_(make_pg_idempotency_repository(pool, crash_before_idempotent_commit)),
      view_{*status_,   *transaction_, *tokens_, *benches_, *experiments_, *models_,
            *families_, *controllers_, *jobs_,   *agents_,  *campaigns_,   *idempotency_} {}

}  // namespace vvt::server::pg
