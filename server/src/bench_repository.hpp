#pragma once
// Storage of the bench resource (name, driver, agent token hash, operating point). What agents do
// on a bench is AgentRepository's. An interface free of SQLite types; each call is one
// transaction.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "paged.hpp"
#include "store.hpp"

namespace vvt::server {

struct BenchRecord {
  std::int64_t id = 0;
  std::string name;
  std::string description;
  std::string driver;  // sim | udp | replay | real
  std::string status;  // online | offline (what the agent hub last recorded)
  nlohmann::json operating_point = nlohmann::json::object();
  std::optional<std::string> last_seen_at;
  std::string created_at;
};

struct NewBench {
  std::string name;
  std::string description;
  std::string driver = "sim";
  nlohmann::json operating_point = nlohmann::json::object();
  std::string agent_token_hash;
};

class BenchRepository {
 public:
  virtual ~BenchRepository() = default;

  // nullopt when a bench of that name exists.
  virtual std::optional<BenchRecord> create(const NewBench& bench) = 0;
  virtual Paged<BenchRecord> list(std::int64_t limit, std::int64_t offset) = 0;
  virtual std::optional<BenchRecord> get(std::int64_t id) = 0;
  virtual bool exists(std::int64_t id) = 0;
  // nullopt when there is no such bench.
  virtual std::optional<BenchRecord> set_agent_token_hash(std::int64_t id,
                                                          const std::string& hash) = 0;
  enum class Remove { removed, not_found, in_use };  // in_use: experiments or deployments
  virtual Remove remove(std::int64_t id) = 0;
};

std::unique_ptr<BenchRepository> make_sqlite_bench_repository(Store& store);

}  // namespace vvt::server
