#include "pg/pg_campaign_repository.hpp"

#include "clock.hpp"
#include "pg/pg_pool.hpp"

namespace vvt::server::pg {

namespace {

constexpr const char* kPgCampaignColumns =
    "id, name, config, steps, report IS NOT NULL, report_job_id, created_at, updated_at";

nlohmann::json pg_campaign_row(const PgResult& r, int i) {
  return {
      {"id", r.int64(i, 0)},
      {"name", r.text(i, 1)},
      {"has_report", r.boolean(i, 4)},
      {"report_job_id", r.is_null(i, 5) ? nlohmann::json(nullptr) : nlohmann::json(r.int64(i, 5))},
      {"created_at", r.text(i, 6)},
      {"updated_at", r.text(i, 7)}};
}

class PgCampaignRepository final : public CampaignRepository {
 public:
  explicit PgCampaignRepository(PgPool& pool) : pool_(pool) {}

  std::int64_t create(const std::string& name, const nlohmann::json& config) override {
    return pool_.transaction([&](PgConnection& c) {
      const std::string now = now_iso8601();
      return c
          .query_with(
              "INSERT INTO campaigns(name, config, created_at, updated_at) VALUES ($1, "
              "$2, $3, $4) RETURNING id",
              name, config.dump(), now, now)
          .int64(0, 0);
    });
  }

  std::optional<nlohmann::json> get(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<nlohmann::json> {
      auto r = c.query_with(
          std::string("SELECT ") + kPgCampaignColumns + " FROM campaigns WHERE id = $1", id);
      if (r.rows() == 0) return std::nullopt;
      nlohmann::json out = pg_campaign_row(r, 0);
      out["config"] = nlohmann::json::parse(r.text(0, 2));
      out["steps"] = nlohmann::json::parse(r.text(0, 3));
      return out;
    });
  }

  nlohmann::json list(std::int64_t limit, std::int64_t offset) override {
    return pool_.transaction([&](PgConnection& c) {
      nlohmann::json items = nlohmann::json::array();
      auto r = c.query_with(std::string("SELECT ") + kPgCampaignColumns +
                                " FROM campaigns ORDER BY id DESC LIMIT $1 OFFSET $2",
                            limit, offset);
      for (int i = 0; i < r.rows(); ++i) items.push_back(pg_campaign_row(r, i));
      const auto total = c.query("SELECT count(*) FROM campaigns").int64(0, 0);
      return nlohmann::json{{"items", std::move(items)}, {"total", total}};
    });
  }

  bool put_step(std::int64_t id, const std::string& key, const std::string& status,
                const nlohmann::json& result) override {
    return pool_.transaction([&](PgConnection& c) {
      // Read-modify-write of the steps object: the row lock keeps two steps put at once from
      // losing one.
      auto r = c.query_with("SELECT steps FROM campaigns WHERE id = $1 FOR UPDATE", id);
      if (r.rows() == 0) return false;
      nlohmann::json steps = nlohmann::json::parse(r.text(0, 0));
      const std::string now = now_iso8601();
      steps[key] = {{"status", status}, {"result", result}, {"updated_at", now}};
      c.query_with("UPDATE campaigns SET steps = $1, updated_at = $2 WHERE id = $3", steps.dump(),
                   now, id);
      return true;
    });
  }

  std::optional<nlohmann::json> report(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<nlohmann::json> {
      auto r =
          c.query_with("SELECT report FROM campaigns WHERE id = $1 AND report IS NOT NULL", id);
      if (r.rows() == 0) return std::nullopt;
      return nlohmann::json::parse(r.text(0, 0));
    });
  }

  void store_report(std::int64_t id, std::int64_t job_id, const nlohmann::json& report) override {
    pool_.transaction([&](PgConnection& c) {
      c.query_with(
          "UPDATE campaigns SET report = $1, report_job_id = $2, updated_at = $3 WHERE id = $4",
          report.dump(), job_id, now_iso8601(), id);
    });
  }

 private:
  PgPool& pool_;
};

}  // namespace

std::unique_ptr<CampaignRepository> make_pg_campaign_repository(PgPool& pool) {
  return std::make_unique<PgCampaignRepository>(pool);
}

}  // namespace vvt::server::pg
