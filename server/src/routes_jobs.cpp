// /api/v1/jobs: submit (202), list, get, cancel, re-run. The work runs on the JobRunner's workers.

#include "app_context.hpp"
#include "job_kinds.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "resource_json.hpp"
#include "routes_common.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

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
    const json job = app.repos.transaction([&] {
      check_job_references(app.repos, request);
      return job_json(app.repos.jobs.create(request, std::nullopt));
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
    const auto jobs = app.repos.jobs.list(status, kind, page.limit, page.offset);
    return json_response(200, paged_json(jobs, job_json, page, ctx.request));
  });

  router.add("GET", "/api/v1/jobs/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    return json_response(200, job_json(found(app.repos.jobs.get(id), "job", id)));
  });

  // Queued jobs are cancelled at once; a running one at its executor's next check (between its
  // phases; a computation inside core runs to its end first). Its result is discarded. Finished
  // jobs cannot be cancelled (409).
  router.add("POST", "/api/v1/jobs/{id}/cancel", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    const auto cancel = app.repos.jobs.cancel(id);
    switch (cancel.kind) {
      case JobRepository::Cancel::not_found:
        throw not_found_problem("job", id);
      case JobRepository::Cancel::finished:
        throw conflict("job " + std::to_string(id) + " has already finished (" +
                       cancel.job->status + ")");
      case JobRepository::Cancel::cancelled:
      case JobRepository::Cancel::requested:
        break;
    }
    Response response = json_response(200, job_json(*cancel.job));
    app.jobs.cancel(id);  // recorded first, so that the worker stops on a committed request
    return response;
  });

  // A new job with the same request (e.g. after a crash marked the original failed).
  router.add("POST", "/api/v1/jobs/{id}/rerun", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    const json job = app.repos.transaction([&] {
      const JobRecord original = found(app.repos.jobs.get(id), "job", id);
      if (original.status == "queued" || original.status == "running") {
        throw conflict("job " + std::to_string(id) + " has not finished yet (" + original.status +
                       ")");
      }
      check_job_references(app.repos, original.request);
      return job_json(app.repos.jobs.create(original.request, id));
    });
    app.jobs.enqueue(job["id"].get<std::int64_t>());
    return accepted(job);
  });
}

}  // namespace vvt::server
