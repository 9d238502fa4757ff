#include "comparison_report.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <tuple>

#include "clock.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "resource_json.hpp"
#include "routes_common.hpp"
#include "vvt/api/controller_json.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/control/step_metrics.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/bode.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

constexpr double kBodeLoHz = 0.1, kBodeHiHz = 50.0;  // 50 Hz: below the 5 ms tick's Nyquist
constexpr int kBodePoints = 120;
constexpr int kTickDecimation = 4;  // overlays at 20 ms

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, sep);) out.push_back(part);
  return out;
}

std::optional<std::int64_t> id_in(const json& result, const char* key) {
  if (!result.is_object() || !result.contains(key) || !result[key].is_number_integer()) {
    return std::nullopt;
  }
  return result[key].get<std::int64_t>();
}

// One transition of a recorded step test: output metrics on the cam measurements, the control
// effort on the ticks, both from t0 to the next transition.
json transition_metrics(const ident::MultirateRecord& rec, double t0, double t_end, double from,
                        double to, const CompareOptions& o) {
  std::vector<double> ty, yy;
  for (Eigen::Index i = 0; i < rec.y_time.size(); ++i) {
    if (rec.y_time[i] < t_end) {
      ty.push_back(rec.y_time[i]);
      yy.push_back(rec.y[i]);
    }
  }
  const auto ticks = std::min<Eigen::Index>(
      rec.u.size(), static_cast<Eigen::Index>(std::floor(t_end / rec.input_period_s + 1e-9)));
  if (ty.size() < 2 || ticks < 2 || t0 >= t_end) return nullptr;
  control::StepMetricsOptions so;
  so.t0 = t0;
  so.y_initial = from;
  so.y_final = to;
  so.band_deg = o.settling_band_deg;
  so.effort_window_s = o.effort_window_s;
  const Eigen::Map<const Eigen::VectorXd> t_meas(ty.data(), static_cast<Eigen::Index>(ty.size()));
  const Eigen::Map<const Eigen::VectorXd> y_meas(yy.data(), static_cast<Eigen::Index>(yy.size()));
  const control::StepMetrics out = control::step_metrics(t_meas, y_meas, Eigen::VectorXd(), so);

  // Effort: the command against its mean over the `before_s` before the step, on the ticks; y
  // there is the held measurement the controller saw (step_metrics wants both on one grid).
  Eigen::VectorXd t(ticks), y(ticks), u = rec.u.head(ticks);
  double before_sum = 0.0;
  int before_n = 0;
  std::size_t m = 0;
  double held = yy.front();
  for (Eigen::Index k = 0; k < ticks; ++k) {
    t[k] = static_cast<double>(k) * rec.input_period_s;
    while (m < ty.size() && ty[m] <= t[k] + 1e-12) held = yy[m++];
    y[k] = held;
    if (t[k] < t0 && t[k] >= t0 - o.before_s) {
      before_sum += u[k];
      ++before_n;
    }
  }
  so.u_reference = before_n > 0 ? before_sum / before_n : u[0];
  so.u_ss = so.u_reference;
  const control::StepMetrics effort = control::step_metrics(t, y, u, so);
  return {{"overshoot_deg", out.overshoot_deg},
          {"settling_s", out.settled ? json(out.settling_time_s) : json(nullptr)},
          {"rise_s", api::finite_or_null(out.rise_time_s)},
          {"effort_vs", effort.int_abs_u},
          {"settled", out.settled},
          {"u_before_v", so.u_reference}};
}

struct StepKey {
  double rpm = 0, oil_psi = 0;
  std::string label;  // "pi" | "occ"
};

std::optional<StepKey> parse_step_key(const std::string& key) {
  const auto parts = split(key, ':');
  if (parts.size() != 4 || parts[0] != "step") return std::nullopt;
  try {
    return StepKey{std::stod(parts[1]), std::stod(parts[2]), parts[3]};
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// What the report reads of one recorded step test.
struct StepRow {
  StepKey key;
  std::int64_t experiment_id = 0;
  std::optional<std::int64_t> bench_id;
  std::string status;
  json config;
  ident::MultirateRecord record;
};

struct DesignRow {
  std::string label;
  std::int64_t controller_id = 0;
  std::optional<std::int64_t> job_id;
  json controller;  // the resource (model_id, kind, ...)
  json body;        // Controller JSON
  json params;
  std::vector<ValidationModel> models;
};

// Everything the report needs, read in one short pass before the computation.
struct Inputs {
  json campaign;
  json family;  // the row and its models' resources
  std::vector<json> model_bodies;
  std::vector<json> mode_removal;
  std::vector<DesignRow> designs;
  std::vector<StepRow> steps;
};

Inputs read_inputs(Repositories& repos, const json& campaign) {
  Inputs in;
  in.campaign = campaign;
  const json& steps = campaign["steps"];
  auto result_of = [&](const std::string& key) -> json {
    if (!steps.contains(key) || steps[key].value("status", "") != "done") return nullptr;
    return steps[key]["result"];
  };
  auto model = [&](std::int64_t id) { return found(repos.models.get(id), "model", id); };
  if (auto family_id = id_in(result_of("family"), "family_id")) {
    if (const auto f = repos.families.get(*family_id)) {
      in.family = {{"id", f->id},
                   {"name", f->name},
                   {"nominal_model_id", optional_id_json(f->nominal_model_id)},
                   {"models", json::array()}};
      std::vector<ModelRecord> members = repos.models.in_family(*family_id, true);
      // The report lists them by oil pressure, then speed (null first, as SQL orders them).
      std::stable_sort(members.begin(), members.end(), [](const auto& a, const auto& b) {
        return std::tie(a.oil_psi, a.rpm, a.id) < std::tie(b.oil_psi, b.rpm, b.id);
      });
      for (const auto& m : members) {
        in.family["models"].push_back(model_json(m));
        in.model_bodies.push_back(model_body(m));
      }
    }
  }
  for (auto it = steps.begin(); it != steps.end(); ++it) {
    const std::string& key = it.key();
    const json result = result_of(key);
    if (result.is_null()) continue;
    if (key.rfind("identify:", 0) == 0) {
      if (auto id = id_in(result, "model4_id")) in.mode_removal.push_back(model_json(model(*id)));
    } else if (key.rfind("design:", 0) == 0) {
      const auto controller_id = id_in(result, "controller_id");
      if (!controller_id) continue;
      DesignRow d;
      d.label = key.substr(7);
      d.controller_id = *controller_id;
      d.job_id = id_in(result, "job_id");
      const ControllerRecord controller =
          found(repos.controllers.get(*controller_id), "controller", *controller_id);
      d.controller = controller_json(controller);
      d.body = controller_body(controller);
      if (d.job_id) {
        if (const auto job = repos.jobs.get(*d.job_id)) {
          d.params = job->request.value("params", json::object());
        }
      }
      const auto family_id = in.family.is_object()
                                 ? std::optional<std::int64_t>(in.family["id"].get<std::int64_t>())
                                 : std::nullopt;
      d.models = load_validation_models(repos, *controller_id, family_id);
      in.designs.push_back(std::move(d));
    } else if (auto step = parse_step_key(key)) {
      const auto experiment_id = id_in(result, "experiment_id");
      if (!experiment_id) continue;
      const auto e = repos.experiments.get(*experiment_id);
      if (!e) continue;
      StepRow row;
      row.key = *step;
      row.experiment_id = *experiment_id;
      row.bench_id = e->bench_id;
      row.status = e->status;
      row.config = e->config;
      if (row.status == "complete") {
        row.record =
            found(repos.experiments.load(*experiment_id), "experiment", *experiment_id).record;
      }
      in.steps.push_back(std::move(row));
    }
  }
  return in;
}

json family_section(const Inputs& in) {
  if (!in.family.is_object()) return nullptr;
  json out = in.family;
  json models = json::array();
  const std::vector<double> omega = lti::log_frequencies_rad(kBodeLoHz, kBodeHiHz, kBodePoints);
  json f_hz = json::array();
  for (double w : omega) f_hz.push_back(w / (2 * std::numbers::pi));
  for (std::size_t i = 0; i < in.family["models"].size(); ++i) {
    const json& m = in.family["models"][i];
    const json& body = in.model_bodies[i];
    const json& continuous = body.contains("continuous") ? body["continuous"] : body;
    json entry = {{"model_id", m["id"]},
                  {"experiment_id", m["experiment_id"]},
                  {"rpm", m["operating_point"]["rpm"]},
                  {"oil_psi", m["operating_point"]["oil_psi"]},
                  {"nominal", m["id"] == in.family["nominal_model_id"]},
                  {"order", body.value("order", json(nullptr))},
                  {"tf", continuous.value("tf", json(nullptr))}};
    try {
      const lti::StateSpace sys = api::model_from_json(continuous, "model");
      const lti::Bode b = lti::bode_siso(sys, omega);
      entry["bode"] = {
          {"f_hz", f_hz},
          {"mag_db", std::vector<double>(b.magnitude_db.begin(), b.magnitude_db.end())},
          {"phase_deg", std::vector<double>(b.phase_deg.begin(), b.phase_deg.end())}};
    } catch (const std::exception& e) {
      entry["bode"] = nullptr;
      entry["bode_error"] = e.what();
    }
    models.push_back(std::move(entry));
  }
  out["models"] = std::move(models);
  return out;
}

json design_section(const DesignRow& d, const DeployMinima& minima) {
  const json design = d.body.value("design", json::object());
  json out = {{"label", d.label},
              {"controller_id", d.controller_id},
              {"model_id", d.controller.value("model_id", json(nullptr))},
              {"job_id", d.job_id ? json(*d.job_id) : json(nullptr)},
              {"params", d.params},
              {"verdict", design.value("verdict", json(nullptr))},
              {"variant", design.value("variant", json(nullptr))},
              {"iterations", design.value("iterations", json::array())}};
  try {
    const control::Controller c = api::controller_from_json(d.body);
    out["inputs"] = c.discrete.outputs();
    if (d.models.empty()) {
      out["validation"] = {{"ok", false}, {"failure", "no model to validate on"}};
    } else {
      const DeployValidation v = validate_for_bench(c, d.models, minima);
      json validation = v.report;
      validation["ok"] = v.passed;
      validation["failure"] = v.failure;
      out["validation"] = std::move(validation);
    }
  } catch (const std::exception& e) {
    out["validation"] = {{"ok", false}, {"failure", e.what()}};
  }
  return out;
}

struct StepPlan {
  std::vector<double> steps_deg;
  double hold_s = 0;
};

std::optional<StepPlan> step_plan(const json& config) {
  const json plan = config.value("plan", json::object());
  if (plan.value("kind", "") != "step_test" || !plan.contains("steps_deg") ||
      !plan.contains("hold_s")) {
    return std::nullopt;
  }
  StepPlan p;
  for (const auto& v : plan["steps_deg"]) p.steps_deg.push_back(v.get<double>());
  p.hold_s = plan["hold_s"].get<double>();
  return p;
}

json decimated_series(const StepRow& row) {
  json t = json::array(), r = json::array(), u = json::array();
  for (Eigen::Index k = 0; k < row.record.u.size(); k += kTickDecimation) {
    t.push_back(static_cast<double>(k) * row.record.input_period_s);
    r.push_back(row.record.r[k]);
    u.push_back(row.record.u[k]);
  }
  return {{"t_s", std::move(t)}, {"r_deg", std::move(r)}, {"u_v", std::move(u)}};
}

}  // namespace

CompareOptions compare_options(const json& params) {
  ObjectReader in(params, "params");
  CompareOptions o;
  if (auto v = in.optional_number("settling_band_deg")) {
    if (!(*v > 0 && *v <= 10)) {
      throw unprocessable("params.settling_band_deg must be in (0, 10]",
                          "params.settling_band_deg");
    }
    o.settling_band_deg = *v;
  }
  if (auto v = in.optional_number("effort_window_s")) {
    if (!(*v > 0 && *v <= 60)) {
      throw unprocessable("params.effort_window_s must be in (0, 60]", "params.effort_window_s");
    }
    o.effort_window_s = *v;
  }
  in.done();
  return o;
}

json step_test_metrics(const ident::MultirateRecord& record, const std::vector<double>& steps_deg,
                       double hold_s, const CompareOptions& options) {
  json out = {{"advance", nullptr}, {"retard", nullptr}};
  for (std::size_t i = 1; i < steps_deg.size(); ++i) {
    const char* side = steps_deg[i] > steps_deg[i - 1]   ? "advance"
                       : steps_deg[i] < steps_deg[i - 1] ? "retard"
                                                         : nullptr;
    if (!side || !out[side].is_null()) continue;  // the first of each kind, as in Table 3
    const double t0 = static_cast<double>(i) * hold_s;
    out[side] =
        transition_metrics(record, t0, t0 + hold_s, steps_deg[i - 1], steps_deg[i], options);
  }
  return out;
}

JobCommit run_compare_job(Repositories& repos, const DeployMinima& minima, const JobInput& job) {
  CampaignRepository& campaigns = repos.campaigns;
  const auto campaign_id = job.request.at("campaign_id").get<std::int64_t>();
  const CompareOptions options = compare_options(job.request.value("params", json::object()));
  const auto campaign = campaigns.get(campaign_id);
  if (!campaign) throw std::runtime_error("campaign " + std::to_string(campaign_id) + " is gone");
  Inputs in = read_inputs(repos, *campaign);
  job.set_progress(0.3);

  json report = {{"campaign",
                  {{"id", campaign_id},
                   {"name", (*campaign)["name"]},
                   {"created_at", (*campaign)["created_at"]}}},
                 {"generated_at", now_iso8601()},
                 {"job_id", job.id},
                 {"family", family_section(in)}};
  json removal = json::array();
  for (const json& m : in.mode_removal) {
    removal.push_back({{"model_id", m["id"]},
                       {"experiment_id", m["experiment_id"]},
                       {"rpm", m["operating_point"]["rpm"]},
                       {"oil_psi", m["operating_point"]["oil_psi"]},
                       {"order", m.value("order", json(nullptr))},
                       {"removed_mode_hz", m.value("removed_mode_hz", json(nullptr))},
                       {"residual_resonance", m.value("residual_resonance", json(nullptr))}});
  }
  report["mode_removal"] = std::move(removal);
  json designs = json::array();
  std::map<std::int64_t, json> model_of;  // controller -> the model it was designed on
  for (const DesignRow& d : in.designs) {
    designs.push_back(design_section(d, minima));
    model_of[d.controller_id] = designs.back()["model_id"];
  }
  report["designs"] = std::move(designs);
  job.set_progress(0.6);

  // Table 3: one row per operating point, PI and OCC side by side, in the paper's order
  // (45 psi then 60 psi, rising rpm).
  std::map<std::tuple<double, double>, json> rows;
  json overlays = json::array();
  for (const StepRow& s : in.steps) {
    json& row = rows[{s.key.oil_psi, s.key.rpm}];
    if (row.is_null()) row = {{"rpm", s.key.rpm}, {"oil_psi", s.key.oil_psi}};
    const json lineage = s.config.value("lineage", json::object());
    json side = {{"experiment_id", s.experiment_id},
                 {"bench_id", s.bench_id ? json(*s.bench_id) : json(nullptr)},
                 {"controller_id", lineage.value("controller_id", json(nullptr))},
                 {"deployment_id", lineage.value("deployment_id", json(nullptr))},
                 {"model_id", nullptr},
                 {"status", s.status}};
    if (side["controller_id"].is_number_integer()) {
      const auto it = model_of.find(side["controller_id"].get<std::int64_t>());
      if (it != model_of.end()) side["model_id"] = it->second;
    }
    const auto plan = step_plan(s.config);
    if (s.status == "complete" && plan) {
      const json m = step_test_metrics(s.record, plan->steps_deg, plan->hold_s, options);
      side["advance"] = m["advance"];
      side["retard"] = m["retard"];
      json overlay = {
          {"rpm", s.key.rpm},
          {"oil_psi", s.key.oil_psi},
          {"label", s.key.label},
          {"experiment_id", s.experiment_id},
          {"ticks", decimated_series(s)},
          {"measurements",
           {{"t_s", std::vector<double>(s.record.y_time.begin(), s.record.y_time.end())},
            {"y_deg", std::vector<double>(s.record.y.begin(), s.record.y.end())}}}};
      for (std::size_t i = 1; i < plan->steps_deg.size(); ++i) {
        const char* name =
            plan->steps_deg[i] > plan->steps_deg[i - 1] ? "advance_at_s" : "retard_at_s";
        if (!overlay.contains(name)) overlay[name] = static_cast<double>(i) * plan->hold_s;
      }
      overlays.push_back(std::move(overlay));
    } else {
      side["advance"] = nullptr;
      side["retard"] = nullptr;
    }
    if (s.bench_id) row["bench_id"] = *s.bench_id;
    row[s.key.label] = std::move(side);
  }
  json table = json::array();
  for (auto& [key, row] : rows) table.push_back(std::move(row));
  report["table3"] = {{"settling_band_deg", options.settling_band_deg},
                      {"effort_window_s", options.effort_window_s},
                      {"rows", std::move(table)}};
  report["steps"] = std::move(overlays);
  job.set_progress(0.9);

  const auto row_count = report["table3"]["rows"].size();
  return [&campaigns, campaign_id, job_id = job.id, report = std::move(report), row_count] {
    campaigns.store_report(campaign_id, job_id, report);
    return json{{"campaign_id", campaign_id},
                {"rows", row_count},
                {"report", "/api/v1/campaigns/" + std::to_string(campaign_id) + "/report"}};
  };
}

}  // namespace vvt::server
