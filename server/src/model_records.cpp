#include "model_records.hpp"

#include "clock.hpp"
#include "problem.hpp"
#include "routes_common.hpp"

namespace vvt::server {

using nlohmann::json;

const char* const kModelColumns =
    "id, name, kind, source, experiment_id, family_id, rpm, oil_psi, oil_temp_c, body, created_at";

namespace {

// The row's own members (everything but the stored body).
json row_members(Statement& s) {
  json out = json::object();
  out["id"] = s.int64(0);
  out["name"] = s.text(1);
  out["kind"] = s.text(2);
  out["source"] = s.text(3);
  out["experiment_id"] = optional_id_json(s.optional_int64(4));
  out["family_id"] = optional_id_json(s.optional_int64(5));
  out["operating_point"] = {{"rpm", optional_number_json(s.optional_real(6))},
                            {"oil_psi", optional_number_json(s.optional_real(7))},
                            {"oil_temp_c", optional_number_json(s.optional_real(8))}};
  out["created_at"] = s.text(10);
  return out;
}

}  // namespace

json model_json(Statement& s) {
  json out = stored_json(s.text(9));
  const json row = row_members(s);
  for (auto it = row.begin(); it != row.end(); ++it) out[it.key()] = it.value();
  return out;
}

std::string select_model_text(Database& db, std::int64_t id) {
  auto s = db.prepare(sql_select(kModelColumns, " FROM models WHERE id = ?"));
  s->bind(1, id);
  if (!s->step()) throw not_found("model " + std::to_string(id) + " does not exist");
  std::string row = row_members(*s).dump();
  const std::string body = s->text(9);  // a JSON object without the row's member names
  if (body.size() > 2) {
    row.back() = ',';
    row.append(body, 1, std::string::npos);
  }
  return row;
}

std::int64_t insert_model(Database& db, const NewModel& m) {
  // The row's members are added when the model is read; the body must not carry them.
  json body = m.body;
  for (const char* key : {"id", "name", "kind", "source", "experiment_id", "family_id",
                          "operating_point", "created_at"}) {
    body.erase(key);
  }
  db.prepare(
        "INSERT INTO models(name, kind, source, experiment_id, family_id, rpm, oil_psi, "
        "oil_temp_c, body, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
      ->bind(1, m.name)
      .bind(2, m.kind)
      .bind(3, m.source)
      .bind(4, m.experiment_id)
      .bind(5, m.family_id)
      .bind(6, m.rpm)
      .bind(7, m.oil_psi)
      .bind(8, m.oil_temp_c)
      .bind(9, body.dump())
      .bind(10, now_iso8601())
      .run();
  return db.last_insert_rowid();
}

json select_model(Database& db, std::int64_t id) {
  auto s = db.prepare(sql_select(kModelColumns, " FROM models WHERE id = ?"));
  s->bind(1, id);
  if (!s->step()) throw not_found("model " + std::to_string(id) + " does not exist");
  return model_json(*s);
}

json select_model_body(Database& db, std::int64_t id) {
  auto s = db.prepare("SELECT body FROM models WHERE id = ?");
  s->bind(1, id);
  if (!s->step()) throw not_found("model " + std::to_string(id) + " does not exist");
  return stored_json(s->text(0));
}

void require_model(Database& db, std::int64_t id, const std::string& field) {
  auto s = db.prepare("SELECT 1 FROM models WHERE id = ?");
  s->bind(1, id);
  if (!s->step()) throw unprocessable("model " + std::to_string(id) + " does not exist", field);
}

void require_family(Database& db, std::int64_t id, const std::string& field) {
  auto s = db.prepare("SELECT 1 FROM families WHERE id = ?");
  s->bind(1, id);
  if (!s->step()) throw unprocessable("family " + std::to_string(id) + " does not exist", field);
}

}  // namespace vvt::server
