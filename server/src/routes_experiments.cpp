// /api/v1/experiments: CSV import (text/csv body), list, get, samples export as CSV and JSON,
// delete. Commanded experiments (a bench runs PRBS/step) arrive with the agent connection.

#include <chrono>
#include <sstream>
#include <thread>

#include "app_context.hpp"
#include "problem.hpp"
#include "resource_json.hpp"
#include "routes_common.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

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

        const auto id = app.repos.transaction([&] {
          if (bench_id && !app.repos.benches.exists(*bench_id)) {
            throw missing_reference("bench", *bench_id, "bench_id");
          }
          const auto new_id = app.repos.experiments.import(name, bench_id, csv);
          ImportGauge gauge(app.metrics);  // counts imports with rows written but not committed
          if (app.config.test_hold_ms > 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(app.config.test_hold_ms));
          }
          return new_id;
        });
        const json out = experiment_json(found(app.repos.experiments.get(id), "experiment", id));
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
    const ExperimentFilter filter{bench_id, kind, status, rpm_min, rpm_max, after, before};
    const auto experiments = app.repos.experiments.list(filter, page.limit, page.offset);
    return json_response(200, paged_json(experiments, experiment_json, page, ctx.request));
  });

  router.add("GET", "/api/v1/experiments/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    return json_response(200,
                         experiment_json(found(app.repos.experiments.get(id), "experiment", id)));
  });

  router.add_offloaded(
      "GET", "/api/v1/experiments/{id}/samples.csv", Role::viewer, [&app](RouteContext& ctx) {
        check_query(ctx.request, {});
        const auto id = path_id(ctx);
        const auto e = found(app.repos.experiments.load(id), "experiment", id);
        std::ostringstream out;
        api::write_experiment_csv(out, e.metadata, e.record, !api::measurements_on_grid(e.record));
        Response r;
        r.content_type = "text/csv";
        r.headers.emplace_back("Content-Disposition", "attachment; filename=\"experiment-" +
                                                          std::to_string(id) + ".csv\"");
        r.body = out.str();
        return r;
      });

  router.add_offloaded("GET", "/api/v1/experiments/{id}/samples", Role::viewer,
                       [&app](RouteContext& ctx) {
                         check_query(ctx.request, {});
                         const auto id = path_id(ctx);
                         const auto e = found(app.repos.experiments.load(id), "experiment", id);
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
    switch (app.repos.experiments.remove(id)) {
      case ExperimentRepository::Remove::not_found:
        throw not_found_problem("experiment", id);
      case ExperimentRepository::Remove::in_use:
        throw conflict("experiment " + std::to_string(id) + " has models identified from it");
      case ExperimentRepository::Remove::removed:
        break;
    }
    return no_content();
  });
}

}  // namespace vvt::server
