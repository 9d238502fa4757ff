#pragma once
// Several repository calls as one transaction, without naming the backend: the SQLite store runs
// them on its write connection (a repository's own transaction nests as a savepoint), a
// PostgreSQL backend would run them on one connection between BEGIN and COMMIT.

#include <functional>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>

#include "store.hpp"

namespace vvt::server {

class UnitOfWork {
 public:
  virtual ~UnitOfWork() = default;
  // Runs fn; what it wrote through any repository commits when it returns and rolls back when it
  // throws.
  virtual void run(const std::function<void()>& fn) = 0;

  // The same, returning fn's result.
  template <class F>
  auto operator()(F&& fn) -> std::invoke_result_t<F&> {
    using R = std::invoke_result_t<F&>;
    if constexpr (std::is_void_v<R>) {
      run([&] { fn(); });
    } else {
      std::optional<R> out;
      run([&] { out.emplace(fn()); });
      return std::move(*out);
    }
  }
};

std::unique_ptr<UnitOfWork> make_sqlite_unit_of_work(Store& store);

}  // namespace vvt::server
