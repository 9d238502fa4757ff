#pragma once
// Storage of models: the Model JSON (design.md section 3) as stored text plus the row's own
// fields. An interface free of SQLite types; each call is one transaction.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "paged.hpp"
#include "store.hpp"

namespace vvt::server {

struct ModelRecord {
  std::int64_t id = 0;
  std::string name;
  std::string kind;    // open | closed
  std::string source;  // entered | identified
  std::optional<std::int64_t> experiment_id, family_id;
  std::optional<std::int64_t> job_id;  // the identify job that made it
  std::optional<double> rpm, oil_psi, oil_temp_c;
  std::string body;  // the Model JSON as stored (an object without the row's member names);
                     // empty when read without it
  std::string created_at;
};

struct NewModel {
  std::string name;
  std::string kind = "open";       // open | closed
  std::string source = "entered";  // entered | identified
  std::optional<std::int64_t> experiment_id;
  std::optional<std::int64_t> family_id;
  std::optional<std::int64_t> job_id;
  std::optional<double> rpm, oil_psi, oil_temp_c;
  nlohmann::json body;  // Model JSON
};

class ModelRepository {
 public:
  virtual ~ModelRepository() = default;

  virtual std::int64_t insert(const NewModel& model) = 0;
  virtual std::optional<ModelRecord> get(std::int64_t id) = 0;
  virtual bool exists(std::int64_t id) = 0;
  virtual Paged<ModelRecord> list(std::optional<std::int64_t> family_id,
                                  std::optional<std::int64_t> experiment_id, std::int64_t limit,
                                  std::int64_t offset) = 0;
  // A family's models ordered by rpm, oil pressure, id; without their bodies unless asked.
  virtual std::vector<ModelRecord> in_family(std::int64_t family_id, bool with_body) = 0;
  enum class Remove { removed, not_found, in_use };  // in_use: a nominal model or a design model
  virtual Remove remove(std::int64_t id) = 0;
};

std::unique_ptr<ModelRepository> make_sqlite_model_repository(Store& store);

}  // namespace vvt::server
