#pragma once
// Storage of controllers: the Controller JSON (design.md section 3) as stored text plus the row's
// own fields. An interface free of SQLite types; each call is one transaction.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "paged.hpp"
#include "store.hpp"

namespace vvt::server {

struct ControllerRecord {
  std::int64_t id = 0;
  std::string name;
  std::string kind;    // pi | occ | occ_integrator | occ_dual_input | manual
  std::string source;  // entered | designed
  std::optional<std::int64_t> model_id;
  std::string body;  // the Controller JSON as stored
  std::string created_at;
  std::optional<std::int64_t> job_id;  // the design job that made it
};

struct NewController {
  std::string name;
  std::string kind;
  std::string source = "entered";
  std::optional<std::int64_t> model_id;
  std::optional<std::int64_t> job_id;
  nlohmann::json body;  // Controller JSON
};

class ControllerRepository {
 public:
  virtual ~ControllerRepository() = default;

  virtual std::int64_t insert(const NewController& controller) = 0;
  virtual std::optional<ControllerRecord> get(std::int64_t id) = 0;
  virtual bool exists(std::int64_t id) = 0;
  virtual Paged<ControllerRecord> list(std::optional<std::int64_t> model_id, std::int64_t limit,
                                       std::int64_t offset) = 0;
  enum class Remove { removed, not_found, in_use };  // in_use: it has deployments
  virtual Remove remove(std::int64_t id) = 0;
};

std::unique_ptr<ControllerRepository> make_sqlite_controller_repository(Store& store);

}  // namespace vvt::server
