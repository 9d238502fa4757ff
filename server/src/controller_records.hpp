#pragma once
// Controller rows: the stored Controller JSON (design.md section 3) plus the row's own fields.

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "database.hpp"

namespace vvt::server {

struct NewController {
  std::string name;
  std::string kind;                // pi | occ | occ_integrator | occ_dual_input | manual
  std::string source = "entered";  // entered | designed
  std::optional<std::int64_t> model_id;
  nlohmann::json body;  // Controller JSON
};

std::int64_t insert_controller(Database& db, const NewController& controller);
// The Controller JSON plus id, name, source, model_id, created_at; 404 Problem if absent.
nlohmann::json select_controller(Database& db, std::int64_t id);
nlohmann::json select_controller_body(Database& db, std::int64_t id);

extern const char* const kControllerColumns;
nlohmann::json controller_json(Statement& s);

}  // namespace vvt::server
