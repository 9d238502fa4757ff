#include "controller_records.hpp"

#include "clock.hpp"
#include "problem.hpp"
#include "routes_common.hpp"

namespace vvt::server {

using nlohmann::json;

const char* const kControllerColumns = "id, name, kind, source, model_id, body, created_at";

json controller_json(Statement& s) {
  json out = stored_json(s.text(5));
  out["id"] = s.int64(0);
  out["name"] = s.text(1);
  out["kind"] = s.text(2);
  out["source"] = s.text(3);
  out["model_id"] = optional_id_json(s.optional_int64(4));
  out["created_at"] = s.text(6);
  return out;
}

std::int64_t insert_controller(Database& db, const NewController& c) {
  db.prepare(
        "INSERT INTO controllers(name, kind, source, model_id, body, created_at) VALUES (?, ?, "
        "?, ?, ?, ?)")
      ->bind(1, c.name)
      .bind(2, c.kind)
      .bind(3, c.source)
      .bind(4, c.model_id)
      .bind(5, c.body.dump())
      .bind(6, now_iso8601())
      .run();
  return db.last_insert_rowid();
}

json select_controller(Database& db, std::int64_t id) {
  auto s = db.prepare(sql_select(kControllerColumns, " FROM controllers WHERE id = ?"));
  s->bind(1, id);
  if (!s->step()) throw not_found("controller " + std::to_string(id) + " does not exist");
  return controller_json(*s);
}

json select_controller_body(Database& db, std::int64_t id) {
  auto s = db.prepare("SELECT body FROM controllers WHERE id = ?");
  s->bind(1, id);
  if (!s->step()) throw not_found("controller " + std::to_string(id) + " does not exist");
  return stored_json(s->text(0));
}

}  // namespace vvt::server
