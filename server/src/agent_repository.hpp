#pragma once
// Storage of what the bench agents do: identities, the per-bench sequence of applied agent
// messages, commanded experiments and their streamed samples, faults, deployments. An interface
// free of SQLite types (a PostgreSQL implementation can follow); SqliteAgentRepository is the
// embedded one. Each call is one transaction.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "store.hpp"
#include "vvt/api/agent_protocol.hpp"
#include "vvt/ident/multirate_record.hpp"

namespace vvt::server {

struct BenchIdentity {
  std::int64_t id = 0;
  std::string name;
  std::string driver;
  std::int64_t last_seq = 0;
};

// What applying one sequenced agent message did.
struct ApplyOutcome {
  enum class Kind { applied, duplicate, gap, rejected } kind = Kind::applied;
  std::int64_t expected_seq = 0;  // gap: the seq the server needs next
  std::string code;               // rejected: a protocol error code ("not_running", ...)
  std::string reason;             // rejected: why, naming the field
  // experiment_done: the stored experiment's final status ("complete", "failed", "stopped").
  std::optional<std::string> experiment_status;
};

struct NewBenchExperiment {
  std::int64_t bench_id = 0;
  std::string kind;  // "prbs" | "step" | "open_loop"
  std::string name;
  double input_period_s = 0.005;
  std::optional<double> kp;
  sim::OperatingPoint operating_point;
  nlohmann::json metadata;  // "# key: value" pairs of an export
  nlohmann::json config;    // {"plan": ..., "seed": ...}
};

class AgentRepository {
 public:
  virtual ~AgentRepository() = default;

  virtual std::optional<BenchIdentity> bench_by_token_hash(const std::string& hash) = 0;
  virtual std::optional<BenchIdentity> bench(std::int64_t id) = 0;
  virtual std::int64_t last_seq(std::int64_t bench_id) = 0;
  virtual void touch(std::int64_t bench_id, const std::string& status) = 0;  // online/offline

  // Applies samples, fault or experiment_done number `seq` of the bench exactly once, in order.
  virtual ApplyOutcome apply(std::int64_t bench_id, const api::agent::AgentMessage& message) = 0;

  // A running experiment on the bench, unless one runs there already (then nullopt).
  virtual std::optional<std::int64_t> create_bench_experiment(const NewBenchExperiment& e) = 0;
  // Marks a commanded experiment failed when its command never reached the agent.
  virtual void fail_experiment(std::int64_t experiment_id, const std::string& reason) = 0;
  virtual std::optional<std::int64_t> running_experiment(std::int64_t bench_id) = 0;

  // {"items": newest first, "total"}
  virtual nlohmann::json faults(std::int64_t bench_id, std::int64_t limit, std::int64_t offset) = 0;

  // Deployments: created pending with the validation report; status changes go to the history.
  virtual std::int64_t create_deployment(std::int64_t controller_id, std::int64_t bench_id,
                                         const nlohmann::json& validation) = 0;
  virtual void deployment_status(std::int64_t deployment_id, const std::string& status,
                                 const std::string& detail) = 0;
  virtual std::optional<nlohmann::json> deployment(std::int64_t deployment_id) = 0;
  virtual nlohmann::json deployments(std::optional<std::int64_t> bench_id, std::int64_t limit,
                                     std::int64_t offset) = 0;
  virtual std::optional<std::int64_t> active_deployment(std::int64_t bench_id) = 0;
};

// The sequence rule of the agents' messages, in every backend: a message numbered seq after the
// bench's last applied one is applied if it is the next (nullopt), a duplicate if already
// applied, a gap otherwise (with the expected seq).
std::optional<ApplyOutcome> out_of_sequence(std::int64_t seq, std::int64_t applied);

// How an experiment that an agent reports done ends, in every backend: the agent's status and
// reason, unless the stored samples (`record`, and the stored counts) differ from what it recorded
// (failed, saying how) or a complete record is not a valid experiment (failed, saying why).
struct ExperimentEnd {
  std::string status;
  std::string error;  // empty: none
};
ExperimentEnd experiment_end(const api::agent::ExperimentDone& done, ident::MultirateRecord record,
                             std::int64_t stored_ticks, std::int64_t stored_measurements,
                             double input_period_s);

std::unique_ptr<AgentRepository> make_sqlite_agent_repository(Store& store);

}  // namespace vvt::server
