#pragma once
// Every repository of one backend (SqliteRepositories or PgRepositories), for the tests whose
// aggregates refer to others' rows (an experiment's bench, a model's experiment, ...):
// BothBackends<RepositorySet> runs them on both, `all()` is the Repositories view.

#include <memory>

#include "both_backends.hpp"
#include "pg/pg_repositories.hpp"
#include "repositories.hpp"

namespace vvt::server {

class RepositorySet {
 public:
  explicit RepositorySet(Store& store)
      : sqlite_(std::make_unique<SqliteRepositories>(store, false)), view_(&sqlite_->get()) {}
  explicit RepositorySet(pg::PgPool& pool)
      : pg_(std::make_unique<pg::PgRepositories>(
            pool, pool.transaction([](pg::PgConnection& c) { return pg::pg_schema_version(c); }),
            false)),
        view_(&pg_->get()) {}
  Repositories& all() { return *view_; }

 private:
  std::unique_ptr<SqliteRepositories> sqlite_;
  std::unique_ptr<pg::PgRepositories> pg_;
  Repositories* view_;
};

inline std::unique_ptr<RepositorySet> sqlite_repository_set(Store& store) {
  return std::make_unique<RepositorySet>(store);
}
inline std::unique_ptr<RepositorySet> pg_repository_set(pg::PgPool& pool) {
  return std::make_unique<RepositorySet>(pool);
}

// The fixture of the repository tests on both backends.
class RepositoryTest : public BothBackends<RepositorySet> {
 protected:
  RepositoryTest() : BothBackends(sqlite_repository_set, pg_repository_set) {}
  Repositories& all() { return repo->all(); }
};

}  // namespace vvt::server
