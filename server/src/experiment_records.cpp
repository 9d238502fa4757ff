#include "experiment_records.hpp"

#include "problem.hpp"
#include "sample_chunks.hpp"

namespace vvt::server {

using nlohmann::json;

json metadata_to_json(const api::ExperimentMetadata& m) {
  json j = json::object();
  if (m.input_period_s) j["input_period_s"] = *m.input_period_s;
  if (m.kp) j["kp"] = *m.kp;
  if (m.rpm) j["rpm"] = *m.rpm;
  if (m.oil_psi) j["oil_psi"] = *m.oil_psi;
  if (m.oil_temp_c) j["oil_temp_c"] = *m.oil_temp_c;
  if (m.bench) j["bench"] = *m.bench;
  if (!m.other.empty()) j["other"] = m.other;
  return j;
}

api::ExperimentMetadata metadata_from_json(const json& j) {
  api::ExperimentMetadata m;
  auto number = [&](const char* key, std::optional<double>& out) {
    if (j.contains(key)) out = j.at(key).get<double>();
  };
  number("input_period_s", m.input_period_s);
  number("kp", m.kp);
  number("rpm", m.rpm);
  number("oil_psi", m.oil_psi);
  number("oil_temp_c", m.oil_temp_c);
  if (j.contains("bench")) m.bench = j.at("bench").get<std::string>();
  if (j.contains("other")) m.other = j.at("other").get<std::map<std::string, std::string>>();
  return m;
}

StoredExperiment load_experiment(Database& db, std::int64_t id) {
  StoredExperiment e;
  e.id = id;
  {
    auto s = db.prepare("SELECT input_period_s, metadata FROM experiments WHERE id = ?");
    s->bind(1, id);
    if (!s->step()) throw not_found("experiment " + std::to_string(id) + " does not exist");
    e.record.input_period_s = s->real(0);
    e.metadata = metadata_from_json(json::parse(s->text(1)));
  }
  load_samples(db, id, e.record);
  return e;
}

}  // namespace vvt::server
