#pragma once
// Model rows: the stored Model JSON (design.md section 3) plus the row's own fields, and the
// insertion used both by hand entry and by identification jobs.

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "database.hpp"

namespace vvt::server {

struct NewModel {
  std::string name;
  std::string kind = "open";       // open | closed
  std::string source = "entered";  // entered | identified
  std::optional<std::int64_t> experiment_id;
  std::optional<std::int64_t> family_id;
  std::optional<double> rpm, oil_psi, oil_temp_c;
  nlohmann::json body;  // Model JSON
};

std::int64_t insert_model(Database& db, const NewModel& model);
// The resource JSON: the Model JSON members plus id, name, kind, source, experiment_id,
// family_id, operating_point, created_at. 404 Problem if absent.
nlohmann::json select_model(Database& db, std::int64_t id);
// The same resource JSON as text, spliced from the stored body without parsing it (the hot path of
// GET /models/{id}: bodies are large). 404 Problem if absent.
std::string select_model_text(Database& db, std::int64_t id);
// The stored Model JSON only. 404 Problem if absent.
nlohmann::json select_model_body(Database& db, std::int64_t id);
void require_model(Database& db, std::int64_t id, const std::string& field);   // 422 if absent
void require_family(Database& db, std::int64_t id, const std::string& field);  // 422 if absent

// SELECT list and row mapping shared by the list routes.
extern const char* const kModelColumns;
nlohmann::json model_json(Statement& s);

}  // namespace vvt::server
