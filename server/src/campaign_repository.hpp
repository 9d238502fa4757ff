#pragma once
// Storage of campaigns (api/campaign.md): their configuration, the steps done so far, and the
// report their compare job built. An interface free of SQLite types; each call is one
// transaction.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "store.hpp"

namespace vvt::server {

class CampaignRepository {
 public:
  virtual ~CampaignRepository() = default;

  virtual std::int64_t create(const std::string& name, const nlohmann::json& config) = 0;
  // The resource JSON (id, name, config, steps, has_report, report_job_id, created_at,
  // updated_at), or nullopt.
  virtual std::optional<nlohmann::json> get(std::int64_t id) = 0;
  // {"items": newest first, without steps, "total"}
  virtual nlohmann::json list(std::int64_t limit, std::int64_t offset) = 0;
  // Sets steps[key] = {"status", "result", "updated_at"}; false if there is no such campaign.
  virtual bool put_step(std::int64_t id, const std::string& key, const std::string& status,
                        const nlohmann::json& result) = 0;
  virtual std::optional<nlohmann::json> report(std::int64_t id) = 0;
  // Stores the report a compare job built (called inside the job's final transaction).
  virtual void store_report(std::int64_t id, std::int64_t job_id, const nlohmann::json& report) = 0;
};

std::unique_ptr<CampaignRepository> make_sqlite_campaign_repository(Store& store);

}  // namespace vvt::server
