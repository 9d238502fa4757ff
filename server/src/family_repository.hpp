#pragma once
// Storage of model families: a name, a description, the nominal model; a model belongs to at
// most one family (models.family_id). An interface free of SQLite types; each call is one
// transaction.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "paged.hpp"
#include "store.hpp"

namespace vvt::server {

struct FamilyRecord {
  std::int64_t id = 0;
  std::string name;
  std::string description;
  std::optional<std::int64_t> nominal_model_id;
  std::string created_at;
};

class FamilyRepository {
 public:
  virtual ~FamilyRepository() = default;

  // nullopt when a family of that name exists.
  virtual std::optional<FamilyRecord> create(const std::string& name,
                                             const std::string& description) = 0;
  virtual std::optional<FamilyRecord> get(std::int64_t id) = 0;
  virtual bool exists(std::int64_t id) = 0;
  virtual Paged<FamilyRecord> list(std::int64_t limit, std::int64_t offset) = 0;
  enum class Remove { removed, not_found, in_use };  // in_use: it still has models
  virtual Remove remove(std::int64_t id) = 0;

  struct AddModel {
    enum Kind { added, no_family, no_model, already_member, in_other_family } kind = added;
    std::int64_t other_family_id = 0;  // in_other_family
  };
  virtual AddModel add_model(std::int64_t family_id, std::int64_t model_id) = 0;
  enum class RemoveModel { removed, no_family, not_member, is_nominal };
  virtual RemoveModel remove_model(std::int64_t family_id, std::int64_t model_id) = 0;
  enum class SetNominal { set, no_family, not_member };
  virtual SetNominal set_nominal(std::int64_t family_id, std::int64_t model_id) = 0;
};

std::unique_ptr<FamilyRepository> make_sqlite_family_repository(Store& store);

}  // namespace vvt::server
