#include "resource_json.hpp"

#include "routes_common.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

json optional_text_json(const std::optional<std::string>& v) {
  return v ? json(*v) : json(nullptr);
}

json operating_point_json(const std::optional<double>& rpm, const std::optional<double>& oil_psi,
                          const std::optional<double>& oil_temp_c) {
  return {{"rpm", optional_number_json(rpm)},
          {"oil_psi", optional_number_json(oil_psi)},
          {"oil_temp_c", optional_number_json(oil_temp_c)}};
}

// A model's own members (everything but the stored body).
json model_members(const ModelRecord& m) {
  json out = json::object();
  out["id"] = m.id;
  out["name"] = m.name;
  out["kind"] = m.kind;
  out["source"] = m.source;
  out["experiment_id"] = optional_id_json(m.experiment_id);
  out["family_id"] = optional_id_json(m.family_id);
  out["job_id"] = optional_id_json(m.job_id);
  out["operating_point"] = operating_point_json(m.rpm, m.oil_psi, m.oil_temp_c);
  out["created_at"] = m.created_at;
  return out;
}

}  // namespace

json token_json(const TokenRecord& t) {
  return {{"id", t.id},
          {"name", t.name},
          {"role", t.role},
          {"created_at", t.created_at},
          {"revoked_at", optional_text_json(t.revoked_at)}};
}

json bench_json(const BenchRecord& b) {
  return {{"id", b.id},
          {"name", b.name},
          {"description", b.description},
          {"driver", b.driver},
          {"status", b.status},
          {"operating_point", b.operating_point},
          {"last_seen_at", optional_text_json(b.last_seen_at)},
          {"created_at", b.created_at}};
}

json experiment_json(const ExperimentRecord& e) {
  const std::string base = "/api/v1/experiments/" + std::to_string(e.id);
  return {{"id", e.id},
          {"bench_id", optional_id_json(e.bench_id)},
          {"kind", e.kind},
          {"name", e.name},
          {"status", e.status},
          {"input_period_s", e.input_period_s},
          {"kp", optional_number_json(e.kp)},
          {"operating_point", operating_point_json(e.rpm, e.oil_psi, e.oil_temp_c)},
          {"metadata", e.metadata},
          {"config", e.config},
          {"tick_count", e.tick_count},
          {"measurement_count", e.measurement_count},
          {"duration_s", static_cast<double>(e.tick_count) * e.input_period_s},
          {"created_at", e.created_at},
          {"started_at", optional_text_json(e.started_at)},
          {"finished_at", optional_text_json(e.finished_at)},
          {"error", optional_text_json(e.error)},
          {"agent_checksum", optional_text_json(e.agent_checksum)},
          {"links", {{"samples_csv", base + "/samples.csv"}, {"samples_json", base + "/samples"}}}};
}

json model_json(const ModelRecord& m) {
  json out = model_body(m);
  const json row = model_members(m);
  for (auto it = row.begin(); it != row.end(); ++it) out[it.key()] = it.value();
  return out;
}

std::string model_text(const ModelRecord& m) {
  std::string row = model_members(m).dump();
  if (m.body.size() > 2) {  // a JSON object without the row's member names
    row.back() = ',';
    row.append(m.body, 1, std::string::npos);
  }
  return row;
}

json model_body(const ModelRecord& m) {
  return m.body.empty() ? json::object() : stored_json(m.body);
}

json family_json(const FamilyRecord& f, const std::vector<ModelRecord>& members) {
  json models = json::array();
  for (const auto& m : members) {
    models.push_back({{"id", m.id},
                      {"name", m.name},
                      {"operating_point", operating_point_json(m.rpm, m.oil_psi, m.oil_temp_c)}});
  }
  return {{"id", f.id},
          {"name", f.name},
          {"description", f.description},
          {"nominal_model_id", optional_id_json(f.nominal_model_id)},
          {"created_at", f.created_at},
          {"models", std::move(models)},
          {"links", {{"bode", "/api/v1/families/" + std::to_string(f.id) + "/bode"}}}};
}

json controller_json(const ControllerRecord& c) {
  json out = controller_body(c);
  out["id"] = c.id;
  out["name"] = c.name;
  out["kind"] = c.kind;
  out["source"] = c.source;
  out["model_id"] = optional_id_json(c.model_id);
  out["job_id"] = optional_id_json(c.job_id);
  out["created_at"] = c.created_at;
  return out;
}

json controller_body(const ControllerRecord& c) {
  return stored_json(c.body);
}

json job_json(const JobRecord& j) {
  json links = {{"self", "/api/v1/jobs/" + std::to_string(j.id)}};
  if (j.result.is_object()) {
    if (j.result.contains("model_id")) {
      links["model"] = "/api/v1/models/" + std::to_string(j.result["model_id"].get<std::int64_t>());
    }
    if (j.result.contains("controller_id")) {
      links["controller"] =
          "/api/v1/controllers/" + std::to_string(j.result["controller_id"].get<std::int64_t>());
    }
  }
  return {{"id", j.id},
          {"kind", j.kind},
          {"status", j.status},
          {"progress", j.progress},
          {"request", j.request},
          {"result", j.result},
          {"error", optional_text_json(j.error)},
          {"error_code", optional_text_json(j.error_code)},
          {"rerun_of", optional_id_json(j.rerun_of)},
          {"created_at", j.created_at},
          {"started_at", optional_text_json(j.started_at)},
          {"finished_at", optional_text_json(j.finished_at)},
          {"cancel_requested", j.cancel_requested},
          {"links", links}};
}

}  // namespace vvt::server
