#pragma once
// Storage of experiments and their samples (in chunks, sample_chunks.hpp). Imports come whole;
// commanded experiments are created and fed by AgentRepository. An interface free of SQLite
// types; each call is one transaction.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "paged.hpp"
#include "store.hpp"
#include "vvt/api/experiment_csv.hpp"

namespace vvt::server {

struct ExperimentRecord {
  std::int64_t id = 0;
  std::optional<std::int64_t> bench_id;
  std::string kind;  // import | prbs | step | open_loop
  std::string name;
  std::string status;  // pending | running | complete | failed | stopped
  double input_period_s = 0.005;
  std::optional<double> kp, rpm, oil_psi, oil_temp_c;
  nlohmann::json metadata = nlohmann::json::object();
  nlohmann::json config = nlohmann::json::object();
  std::int64_t tick_count = 0;
  std::int64_t measurement_count = 0;
  std::string created_at;
  std::optional<std::string> started_at, finished_at, error, agent_checksum;
};

// All optional; they combine with AND. Timestamps compare as ISO 8601 text, the bounds are
// inclusive for rpm and created_after, exclusive for created_before.
struct ExperimentFilter {
  std::optional<std::int64_t> bench_id;
  std::optional<std::string> kind, status;
  std::optional<double> rpm_min, rpm_max;
  std::optional<std::string> created_after, created_before;
};

// An experiment with its samples, as identification and export use it.
struct StoredExperiment {
  std::int64_t id = 0;
  api::ExperimentMetadata metadata;
  ident::MultirateRecord record;
};

class ExperimentRepository {
 public:
  virtual ~ExperimentRepository() = default;

  // A complete imported experiment with all its samples; returns its id.
  virtual std::int64_t import(const std::string& name, std::optional<std::int64_t> bench_id,
                              const api::ExperimentCsv& csv) = 0;
  virtual std::optional<ExperimentRecord> get(std::int64_t id) = 0;
  virtual bool exists(std::int64_t id) = 0;
  virtual Paged<ExperimentRecord> list(const ExperimentFilter& filter, std::int64_t limit,
                                       std::int64_t offset) = 0;
  virtual std::optional<StoredExperiment> load(std::int64_t id) = 0;
  enum class Remove { removed, not_found, in_use };  // in_use: models were identified from it
  virtual Remove remove(std::int64_t id) = 0;
};

std::unique_ptr<ExperimentRepository> make_sqlite_experiment_repository(Store& store);

// The metadata object stored with an experiment ("# key: value" pairs of its CSV).
nlohmann::json metadata_to_json(const api::ExperimentMetadata& metadata);
api::ExperimentMetadata metadata_from_json(const nlohmann::json& j);

}  // namespace vvt::server
