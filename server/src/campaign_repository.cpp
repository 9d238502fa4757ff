#include "campaign_repository.hpp"

#include "clock.hpp"
#include "database.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

class SqliteCampaignRepository final : public CampaignRepository {
 public:
  explicit SqliteCampaignRepository(Store& store) : store_(store) {}

  std::int64_t create(const std::string& name, const json& config) override {
    return store_.write([&](Database& db) {
      const std::string now = now_iso8601();
      db.prepare("INSERT INTO campaigns(name, config, created_at, updated_at) VALUES (?, ?, ?, ?)")
          ->bind(1, name)
          .bind(2, config.dump())
          .bind(3, now)
          .bind(4, now)
          .run();
      return db.last_insert_rowid();
    });
  }

  std::optional<json> get(std::int64_t id) override {
    return store_.read([&](Database& db) -> std::optional<json> {
      auto s = db.prepare(
          "SELECT id, name, config, steps, report IS NOT NULL, report_job_id, created_at, "
          "updated_at FROM campaigns WHERE id = ?");
      s->bind(1, id);
      if (!s->step()) return std::nullopt;
      json out = row(*s);
      out["config"] = json::parse(s->text(2));
      out["steps"] = json::parse(s->text(3));
      return out;
    });
  }

  json list(std::int64_t limit, std::int64_t offset) override {
    return store_.read([&](Database& db) {
      json items = json::array();
      auto s = db.prepare(
          "SELECT id, name, config, steps, report IS NOT NULL, report_job_id, created_at, "
          "updated_at FROM campaigns ORDER BY id DESC LIMIT ? OFFSET ?");
      s->bind(1, limit).bind(2, offset);
      while (s->step()) items.push_back(row(*s));
      auto n = db.prepare("SELECT COUNT(*) FROM campaigns");
      n->step();
      return json{{"items", std::move(items)}, {"total", n->int64(0)}};
    });
  }

  bool put_step(std::int64_t id, const std::string& key, const std::string& status,
                const json& result) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);  // read-modify-write of the steps object
      auto s = db.prepare("SELECT steps FROM campaigns WHERE id = ?");
      s->bind(1, id);
      if (!s->step()) return false;
      json steps = json::parse(s->text(0));
      const std::string now = now_iso8601();
      steps[key] = {{"status", status}, {"result", result}, {"updated_at", now}};
      db.prepare("UPDATE campaigns SET steps = ?, updated_at = ? WHERE id = ?")
          ->bind(1, steps.dump())
          .bind(2, now)
          .bind(3, id)
          .run();
      tx.commit();
      return true;
    });
  }

  std::optional<json> report(std::int64_t id) override {
    return store_.read([&](Database& db) -> std::optional<json> {
      auto s = db.prepare("SELECT report FROM campaigns WHERE id = ? AND report IS NOT NULL");
      s->bind(1, id);
      if (!s->step()) return std::nullopt;
      return json::parse(s->text(0));
    });
  }

  void store_report(std::int64_t id, std::int64_t job_id, const json& report) override {
    store_.write([&](Database& db) {
      db.prepare("UPDATE campaigns SET report = ?, report_job_id = ?, updated_at = ? WHERE id = ?")
          ->bind(1, report.dump())
          .bind(2, job_id)
          .bind(3, now_iso8601())
          .bind(4, id)
          .run();
    });
  }

 private:
  static json row(Statement& s) {
    return {{"id", s.int64(0)},
            {"name", s.text(1)},
            {"has_report", s.int64(4) != 0},
            {"report_job_id", s.is_null(5) ? json(nullptr) : json(s.int64(5))},
            {"created_at", s.text(6)},
            {"updated_at", s.text(7)}};
  }

  Store& store_;
};

}  // namespace

std::unique_ptr<CampaignRepository> make_sqlite_campaign_repository(Store& store) {
  return std::make_unique<SqliteCampaignRepository>(store);
}

}  // namespace vvt::server
