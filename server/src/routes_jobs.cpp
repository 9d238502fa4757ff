// /api/v1/jobs: submit (202), list, get, cancel, re-run. The work runs on the JobRunner's workers.

#include "app_context.hpp"
#include "clock.hpp"
#include "job_kinds.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "routes_common.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

constexpr const char* kJobColumns =
    "id, kind, status, progress, request, result, error, rerun_of, created_at, started_at, "
    "finished_at, cancel_requested, error_code";

json job_json(Statement& s) {
  const auto id = s.int64(0);
  json result = s.is_null(5) ? json(nullptr) : stored_json(s.text(5));
  json links = {{"self", "/api/v1/jobs/" + std::to_string(id)}};
  if (result.is_object()) {
    if (result.contains("model_id")) {
      links["model"] = "/api/v1/models/" + std::to_string(result["model_id"].get<std::int64_t>());
    }
    if (result.contains("controller_id")) {
      links["controller"] =
          "/api/v1/controllers/" + std::to_string(result["controller_id"].get<std::int64_t>());
    }
  }
  json out = {{"id", id},
              {"kind", s.text(1)},
              {"status", s.text(2)},
              {"progress", s.real(3)},
              {"request", stored_json(s.text(4))},
              {"result", result},
              {"error", s.is_null(6) ? json(nullptr) : json(s.text(6))},
              {"error_code", s.is_null(12) ? json(nullptr) : json(s.text(12))},
              {"rerun_of", optional_id_json(s.optional_int64(7))},
              {"created_at", s.text(8)},
              {"started_at", s.is_null(9) ? json(nullptr) : json(s.text(9))},
              {"finished_at", s.is_null(10) ? json(nullptr) : json(s.text(10))},
              {"cancel_requested", s.int64(11) != 0},
              {"links", links}};
  return out;
}

json select_job(Database& db, std::int64_t id) {
  auto s = db.prepare(sql_select(kJobColumns, " FROM jobs WHERE id = ?"));
  s->bind(1, id);
  if (!s->step()) throw not_found("job " + std::to_string(id) + " does not exist");
  return job_json(*s);
}

std::int64_t insert_job(Database& db, const json& request, std::optional<std::int64_t> rerun_of) {
  db.prepare(
        "INSERT INTO jobs(kind, status, request, rerun_of, created_at) VALUES (?, 'queued', ?, ?, "
        "?)")
      ->bind(1, request.at("kind").get<std::string>())
      .bind(2, request.dump())
      .bind(3, rerun_of)
      .bind(4, now_iso8601())
      .run();
  return db.last_insert_rowid();
}

Response accepted(const json& job) {
  Response r = json_response(202, job);
  r.headers.emplace_back("Location", job["links"]["self"].get<std::string>());
  return r;
}

}  // namespace

void add_job_routes(Router& router, AppContext& app) {
  router.add("POST", "/api/v1/jobs", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const json body = parse_json_object_body(ctx.request);
    // Shape checks need no database; references are checked inside the insert's transaction.
    const json request = normalize_job_request(body);
    const json job = app.store.write([&](Database& db) {
      Transaction tx(db);
      check_job_references(db, request);
      const auto id = insert_job(db, request, std::nullopt);
      json out = select_job(db, id);
      tx.commit();
      return out;
    });
    app.jobs.enqueue(job["id"].get<std::int64_t>());
    return accepted(job);
  });

  router.add("GET", "/api/v1/jobs", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset", "status", "kind"});
    const Page page = parse_page(ctx.request);
    std::optional<std::string> status, kind;
    if (auto it = ctx.request.query.find("status"); it != ctx.request.query.end()) {
      status = it->second;
      if (*status != "queued" && *status != "running" && *status != "succeeded" &&
          *status != "failed" && *status != "cancelled") {
        throw bad_request("status must be queued, running, succeeded, failed or cancelled",
                          "status");
      }
    }
    if (auto it = ctx.request.query.find("kind"); it != ctx.request.query.end()) {
      kind = it->second;
      if (!is_job_kind(*kind))
        throw bad_request("kind must be identify, design, analyze or compare", "kind");
    }
    return app.store.read([&](Database& db) {
      const std::string where = " WHERE (?1 IS NULL OR status = ?1) AND (?2 IS NULL OR kind = ?2)";
      json items = json::array();
      auto s = db.prepare(sql_select(kJobColumns, " FROM jobs") + where +
                          " ORDER BY id LIMIT ?3 OFFSET ?4");
      s->bind(1, status).bind(2, kind).bind(3, page.limit).bind(4, page.offset);
      while (s->step()) items.push_back(job_json(*s));
      auto c = db.prepare("SELECT COUNT(*) FROM jobs" + where);
      c->bind(1, status).bind(2, kind);
      c->step();
      return json_response(200, page_json(std::move(items), c->int64(0), page, ctx.request));
    });
  });

  router.add("GET", "/api/v1/jobs/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    return json_response(200, app.store.read([&](Database& db) { return select_job(db, id); }));
  });

  // Queued jobs are cancelled at once; a running one at its executor's next check (between its
  // phases; a computation inside core runs to its end first). Its result is discarded. Finished
  // jobs cannot be cancelled (409).
  router.add("POST", "/api/v1/jobs/{id}/cancel", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    Response response = app.store.write([&](Database& db) {
      Transaction tx(db);
      json job = select_job(db, id);
      const std::string status = job["status"];
      if (status == "queued") {
        db.prepare(
              "UPDATE jobs SET status = 'cancelled', cancel_requested = 1, finished_at = ?, "
              "error = 'cancelled on request' WHERE id = ?")
            ->bind(1, now_iso8601())
            .bind(2, id)
            .run();
      } else if (status == "running") {
        db.prepare("UPDATE jobs SET cancel_requested = 1 WHERE id = ?")->bind(1, id).run();
      } else {
        throw conflict("job " + std::to_string(id) + " has already finished (" + status + ")");
      }
      json out = select_job(db, id);
      tx.commit();
      return json_response(200, out);
    });
    app.jobs.cancel(id);  // recorded first, so that the worker stops on a committed request
    return response;
  });

  // A new job with the same request (e.g. after a crash marked the original failed).
  router.add("POST", "/api/v1/jobs/{id}/rerun", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    const json job = app.store.write([&](Database& db) {
      Transaction tx(db);
      json original = select_job(db, id);
      const std::string status = original["status"];
      if (status == "queued" || status == "running") {
        throw conflict("job " + std::to_string(id) + " has not finished yet (" + status + ")");
      }
      check_job_references(db, original["request"]);
      const auto new_id = insert_job(db, original["request"], id);
      json out = select_job(db, new_id);
      tx.commit();
      return out;
    });
    app.jobs.enqueue(job["id"].get<std::int64_t>());
    return accepted(job);
  });
}

}  // namespace vvt::server
