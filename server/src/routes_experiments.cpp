// /api/v1/experiments: CSV import (text/csv body), list, get, samples export as CSV and JSON,
// delete. Commanded experiments (a bench runs PRBS/step) arrive with the agent connection.

#include <chrono>
#include <sstream>
#include <thread>

#include "app_context.hpp"
#include "clock.hpp"
#include "experiment_records.hpp"
#include "problem.hpp"
#include "routes_common.hpp"
#include "sample_chunks.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

constexpr const char* kExperimentColumns =
    "id, bench_id, kind, name, status, input_period_s, kp, rpm, oil_psi, oil_temp_c, metadata, "
    "config, tick_count, measurement_count, created_at, started_at, finished_at, error, "
    "agent_checksum";

json experiment_json(Statement& s) {
  const auto id = s.int64(0);
  const std::string base = "/api/v1/experiments/" + std::to_string(id);
  const double period = s.real(5);
  const auto ticks = s.int64(12);
  return {{"id", id},
          {"bench_id", optional_id_json(s.optional_int64(1))},
          {"kind", s.text(2)},
          {"name", s.text(3)},
          {"status", s.text(4)},
          {"input_period_s", period},
          {"kp", optional_number_json(s.optional_real(6))},
          {"operating_point",
           {{"rpm", optional_number_json(s.optional_real(7))},
            {"oil_psi", optional_number_json(s.optional_real(8))},
            {"oil_temp_c", optional_number_json(s.optional_real(9))}}},
          {"metadata", stored_json(s.text(10))},
          {"config", stored_json(s.text(11))},
          {"tick_count", ticks},
          {"measurement_count", s.int64(13)},
          {"duration_s", static_cast<double>(ticks) * period},
          {"created_at", s.text(14)},
          {"started_at", s.is_null(15) ? json(nullptr) : json(s.text(15))},
          {"finished_at", s.is_null(16) ? json(nullptr) : json(s.text(16))},
          {"error", s.is_null(17) ? json(nullptr) : json(s.text(17))},
          {"agent_checksum", s.is_null(18) ? json(nullptr) : json(s.text(18))},
          {"links", {{"samples_csv", base + "/samples.csv"}, {"samples_json", base + "/samples"}}}};
}

json select_experiment(Database& db, std::int64_t id) {
  auto s = db.prepare(sql_select(kExperimentColumns, " FROM experiments WHERE id = ?"));
  s->bind(1, id);
  if (!s->step()) throw not_found("experiment " + std::to_string(id) + " does not exist");
  return experiment_json(*s);
}

// A record that cannot excite the loop is useless for identification: refuse it at the door.
void check_excitation(const ident::MultirateRecord& record) {
  if (record.r.size() < 2) throw unprocessable("the experiment has fewer than 2 ticks", "body");
  if (record.y.size() < 2) {
    throw unprocessable("the experiment has fewer than 2 cam measurements (column y)", "y");
  }
  if (record.r.maxCoeff() == record.r.minCoeff()) {
    throw unprocessable("no excitation: the reference r is constant (no PRBS or step)", "r");
  }
}

// Counts imports between their last row and the commit (tests kill the server in that window).
struct ImportGauge {
  explicit ImportGauge(Metrics& m) : metrics(m) { ++metrics.imports_in_progress; }
  ~ImportGauge() { --metrics.imports_in_progress; }
  Metrics& metrics;
};

}  // namespace

void add_experiment_routes(Router& router, AppContext& app) {
  router.add_offloaded(
      "POST", "/api/v1/experiments", Role::operator_,
      [&app](RouteContext& ctx) {
        check_query(ctx.request, {"name", "bench_id"});
        if (ctx.request.media_type() != "text/csv") {
          throw unsupported_media_type("an experiment import needs Content-Type text/csv, got '" +
                                           ctx.request.header("content-type") + "'",
                                       "text/csv");
        }
        std::string name;
        if (auto it = ctx.request.query.find("name"); it != ctx.request.query.end()) {
          name = it->second;
          if (name.size() > 200) throw unprocessable("name is longer than 200 bytes", "name");
        }
        const auto bench_id = query_id(ctx.request, "bench_id");

        api::ExperimentCsv csv;
        try {
          std::istringstream in(ctx.request.body);
          csv = api::read_experiment_csv(in);
          ident::validate(csv.record);
        } catch (const api::CsvError& e) {
          throw bad_request(std::string("malformed experiment CSV: ") + e.what(), "body");
        } catch (const vvt::DataError& e) {
          throw unprocessable(e.what(), "body");
        } catch (const vvt::InvalidArgument& e) {
          throw unprocessable(e.what(), "body");
        }
        check_excitation(csv.record);

        const auto id = app.store.write([&](Database& db) {
          Transaction tx(db);
          if (bench_id) {
            auto b = db.prepare("SELECT 1 FROM benches WHERE id = ?");
            b->bind(1, *bench_id);
            if (!b->step()) {
              throw unprocessable("bench " + std::to_string(*bench_id) + " does not exist",
                                  "bench_id");
            }
          }
          const std::string now = now_iso8601();
          const auto& m = csv.metadata;
          db.prepare(
                "INSERT INTO experiments(bench_id, kind, name, status, input_period_s, kp, rpm, "
                "oil_psi, oil_temp_c, metadata, tick_count, measurement_count, created_at, "
                "finished_at) VALUES (?, 'import', ?, 'complete', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
              ->bind(1, bench_id)
              .bind(2, name)
              .bind(3, csv.record.input_period_s)
              .bind(4, m.kp)
              .bind(5, m.rpm)
              .bind(6, m.oil_psi)
              .bind(7, m.oil_temp_c)
              .bind(8, metadata_to_json(m).dump())
              .bind(9, static_cast<std::int64_t>(csv.record.r.size()))
              .bind(10, static_cast<std::int64_t>(csv.record.y.size()))
              .bind(11, now)
              .bind(12, now)
              .run();
          const auto new_id = db.last_insert_rowid();
          insert_samples(db, new_id, csv.record);
          ImportGauge gauge(app.metrics);  // counts imports with rows written but not committed
          if (app.config.test_hold_ms > 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(app.config.test_hold_ms));
          }
          tx.commit();
          return new_id;
        });
        const json out = app.store.read([&](Database& db) { return select_experiment(db, id); });
        return created_response(out, "/api/v1/experiments/" + std::to_string(id));
      },
      BodyLimit::bulk);

  // Filters: bench_id, kind, status, rpm_min/rpm_max (inclusive), created_after/created_before
  // (ISO 8601 UTC, a date or a timestamp, compared with created_at as text). All are optional
  // and combine with AND.
  router.add("GET", "/api/v1/experiments", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset", "bench_id", "kind", "status", "rpm_min", "rpm_max",
                              "created_after", "created_before"});
    const Page page = parse_page(ctx.request);
    const auto bench_id = query_id(ctx.request, "bench_id");
    const auto kind = query_choice(ctx.request, "kind", {"import", "prbs", "step", "open_loop"});
    const auto status = query_choice(ctx.request, "status",
                                     {"pending", "running", "complete", "failed", "stopped"});
    const auto rpm_min = query_number(ctx.request, "rpm_min");
    const auto rpm_max = query_number(ctx.request, "rpm_max");
    if (rpm_min && rpm_max && *rpm_min > *rpm_max) {
      throw unprocessable("rpm_min must not exceed rpm_max", "rpm_min");
    }
    const auto after = query_timestamp(ctx.request, "created_after");
    const auto before = query_timestamp(ctx.request, "created_before");
    static constexpr const char* kWhere =
        " FROM experiments WHERE (?1 IS NULL OR bench_id = ?1) AND (?2 IS NULL OR kind = ?2) AND "
        "(?3 IS NULL OR status = ?3) AND (?4 IS NULL OR rpm >= ?4) AND (?5 IS NULL OR rpm <= ?5) "
        "AND (?6 IS NULL OR created_at >= ?6) AND (?7 IS NULL OR created_at < ?7)";
    return app.store.read([&](Database& db) {
      const auto bind_filters = [&](Statement& s) {
        s.bind(1, bench_id).bind(2, kind).bind(3, status).bind(4, rpm_min).bind(5, rpm_max);
        s.bind(6, after).bind(7, before);
      };
      json items = json::array();
      auto s = db.prepare(
          sql_select(kExperimentColumns, std::string(kWhere) + " ORDER BY id LIMIT ?8 OFFSET ?9"));
      bind_filters(*s);
      s->bind(8, page.limit).bind(9, page.offset);
      while (s->step()) items.push_back(experiment_json(*s));
      auto c = db.prepare(std::string("SELECT COUNT(*)") + kWhere);
      bind_filters(*c);
      c->step();
      return json_response(200, page_json(std::move(items), c->int64(0), page, ctx.request));
    });
  });

  router.add("GET", "/api/v1/experiments/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    return json_response(200,
                         app.store.read([&](Database& db) { return select_experiment(db, id); }));
  });

  router.add_offloaded(
      "GET", "/api/v1/experiments/{id}/samples.csv", Role::viewer, [&app](RouteContext& ctx) {
        check_query(ctx.request, {});
        const auto id = path_id(ctx);
        const auto e = app.store.read([&](Database& db) { return load_experiment(db, id); });
        std::ostringstream out;
        api::write_experiment_csv(out, e.metadata, e.record, !api::measurements_on_grid(e.record));
        Response r;
        r.content_type = "text/csv";
        r.headers.emplace_back("Content-Disposition", "attachment; filename=\"experiment-" +
                                                          std::to_string(id) + ".csv\"");
        r.body = out.str();
        return r;
      });

  router.add_offloaded(
      "GET", "/api/v1/experiments/{id}/samples", Role::viewer, [&app](RouteContext& ctx) {
        check_query(ctx.request, {});
        const auto id = path_id(ctx);
        const auto e = app.store.read([&](Database& db) { return load_experiment(db, id); });
        Eigen::VectorXd t(e.record.r.size());
        for (Eigen::Index k = 0; k < t.size(); ++k) {
          t(k) = static_cast<double>(k) * e.record.input_period_s;
        }
        json out = {{"experiment_id", id},
                    {"input_period_s", e.record.input_period_s},
                    {"metadata", metadata_to_json(e.metadata)},
                    {"t", api::vector_to_json(t)},
                    {"r", api::vector_to_json(e.record.r)},
                    {"u", api::vector_to_json(e.record.u)},
                    {"y_time", api::vector_to_json(e.record.y_time)},
                    {"y", api::vector_to_json(e.record.y)}};
        return json_response(200, out);
      });

  router.add("DELETE", "/api/v1/experiments/{id}", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    app.store.write([&](Database& db) {
      Transaction tx(db);
      {
        auto s = db.prepare("SELECT 1 FROM experiments WHERE id = ?");
        s->bind(1, id);
        if (!s->step()) throw not_found("experiment " + std::to_string(id) + " does not exist");
      }
      auto used = db.prepare("SELECT COUNT(*) FROM models WHERE experiment_id = ?");
      used->bind(1, id);
      used->step();
      if (used->int64(0) > 0) {
        throw conflict("experiment " + std::to_string(id) + " has models identified from it");
      }
      db.prepare("DELETE FROM experiments WHERE id = ?")->bind(1, id).run();  // chunks cascade
      tx.commit();
    });
    return no_content();
  });
}

}  // namespace vvt::server
