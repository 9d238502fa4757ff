#include "unit_of_work.hpp"

namespace vvt::server {

namespace {

class SqliteUnitOfWork final : public UnitOfWork {
 public:
  explicit SqliteUnitOfWork(Store& store) : store_(store) {}
  void run(const std::function<void()>& fn) override {
    store_.write([&](Database& db) {
      Transaction tx(db);
      fn();
      tx.commit();
    });
  }

 private:
  Store& store_;
};

}  // namespace

std::unique_ptr<UnitOfWork> make_sqlite_unit_of_work(Store& store) {
  return std::make_unique<SqliteUnitOfWork>(store);
}

}  // namespace vvt::server
