#include "pg/pg_unit_of_work.hpp"

namespace vvt::server::pg {

namespace {

class PgUnitOfWork final : public UnitOfWork {
 public:
  explicit PgUnitOfWork(PgPool& pool) : pool_(pool) {}
  void run(const std::function<void()>& fn) override {
    pool_.transaction([&](PgConnection&) { fn(); });
  }

 private:
  PgPool& pool_;
};

}  // namespace

std::unique_ptr<UnitOfWork> make_pg_unit_of_work(PgPool& pool) {
  return std::make_unique<PgUnitOfWork>(pool);
}

}  // namespace vvt::server::pg
