#pragma once
// Every repository of the server, and the unit of work that groups their calls into one
// transaction. Route handlers, jobs and authentication see only these interfaces; the SQLite set
// is the embedded backend (STORAGE.md says what a second one has to replace).

#include <cstdint>
#include <memory>

#include "agent_repository.hpp"
#include "bench_repository.hpp"
#include "campaign_repository.hpp"
#include "controller_repository.hpp"
#include "experiment_repository.hpp"
#include "family_repository.hpp"
#include "idempotency_repository.hpp"
#include "job_repository.hpp"
#include "model_repository.hpp"
#include "storage_figures.hpp"
#include "store.hpp"
#include "token_repository.hpp"
#include "unit_of_work.hpp"

namespace vvt::server {

// What /health and /metrics report of the storage.
class StorageStatus {
 public:
  virtual ~StorageStatus() = default;
  virtual bool healthy() = 0;  // a query answers
  virtual int schema_version() = 0;
  virtual StorageFigures figures() = 0;
};

struct Repositories {
  StorageStatus& status;
  UnitOfWork& transaction;
  TokenRepository& tokens;
  BenchRepository& benches;
  ExperimentRepository& experiments;
  ModelRepository& models;
  FamilyRepository& families;
  ControllerRepository& controllers;
  JobRepository& jobs;
  AgentRepository& agents;
  CampaignRepository& campaigns;
  IdempotencyRepository& idempotency;
};

// The SQLite repositories on one store, owned.
class SqliteRepositories {
 public:
  // crash_before_idempotent_commit: the test hook of make_sqlite_idempotency_repository.
  SqliteRepositories(Store& store, bool crash_before_idempotent_commit);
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

}  // namespace vvt::server
