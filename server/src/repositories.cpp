#include "repositories.hpp"

namespace vvt::server {

namespace {

class SqliteStorageStatus final : public StorageStatus {
 public:
  explicit SqliteStorageStatus(Store& store) : store_(store) {}
  bool healthy() override { return store_.healthy(); }
  int schema_version() override { return store_.schema_version(); }
  StorageFigures figures() override { return store_.figures(); }

 private:
  Store& store_;
};

}  // namespace

SqliteRepositories::SqliteRepositories(Store& store, bool crash_before_idempotent_commit)
    : status_(std::make_unique<SqliteStorageStatus>(store)),
      transaction_(make_sqlite_unit_of_work(store)),
      tokens_(make_sqlite_token_repository(store)),
      benches_(make_sqlite_bench_repository(store)),
      experiments_(make_sqlite_experiment_repository(store)),
      models_(make_sqlite_model_repository(store)),
      families_(make_sqlite_family_repository(store)),
      controllers_(make_sqlite_controller_repository(store)),
      jobs_(make_sqlite_job_repository(store)),
      agents_(make_sqlite_agent_repository(store)),
      campaigns_(make_sqlite_campaign_repository(store)),
      idempotency_(make_sqlite_idempotency_repository(store, crash_before_idempotent_commit)),
      view_{*status_,   *transaction_, *tokens_, *benches_, *experiments_, *models_,
            *families_, *controllers_, *jobs_,   *agents_,  *campaigns_,   *idempotency_} {}

}  // namespace vvt::server
