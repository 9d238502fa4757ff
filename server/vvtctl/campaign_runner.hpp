#pragma once
// The paper's campaign against a running server and its connected benches (api/campaign.md).
// Every step is an ordinary REST call; the campaign resource on the server records which steps
// are done, so a run that was interrupted resumes without redoing them.

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "http_client.hpp"

namespace vvtctl {

struct CampaignPoint {
  double rpm = 0, oil_psi = 0;
};

// The eight operating points of the paper's Table 3.
std::vector<CampaignPoint> table3_points();
// "all" or "RPM:PSI[,RPM:PSI...]"; UsageError otherwise.
std::vector<CampaignPoint> parse_points(const std::string& text);

struct CampaignOptions {
  std::string name;
  std::optional<long long> resume_id;
  std::vector<CampaignPoint> points = table3_points();
  std::vector<long long> benches;  // empty: every connected simulated bench
  double hold_s = 4.0;             // each step level (the paper's responses settle within ~2.5 s)
  double timeout_s = 900.0;        // per experiment or job
};

class CampaignRunner {
 public:
  using Connect = std::function<std::unique_ptr<vvt::client::HttpClient>()>;
  CampaignRunner(Connect connect, CampaignOptions options, std::ostream& progress);

  // Runs (or resumes) the campaign to its report; returns the campaign id. Throws
  // std::runtime_error naming the step that failed.
  long long run();
  // The stored report of the campaign run() returned.
  nlohmann::json report();

 private:
  struct Bench {
    long long id = 0;
    std::string name;
  };

  void create_or_resume();
  std::vector<Bench> benches();
  void identify(const Bench& bench, const CampaignPoint& point, bool nominal);
  void design_all();
  void step_tests(const Bench& bench, const std::vector<CampaignPoint>& points);
  void step_test(vvt::client::HttpClient& client, const Bench& bench, const CampaignPoint& point,
                 const std::string& label, long long controller_id);
  void compare();

  // The server's record of a step: its result when it is done.
  std::optional<nlohmann::json> done(const std::string& key);
  std::optional<nlohmann::json> started(const std::string& key);
  // The result of a started step whose experiment is complete or still running (resume it);
  // nullopt when there is none or it failed (redo it).
  std::optional<nlohmann::json> resumable(vvt::client::HttpClient& client, const std::string& key);
  void record(vvt::client::HttpClient& client, const std::string& key, const std::string& status,
              const nlohmann::json& result);
  void announce(const std::string& what);  // "[n/N] what"

  nlohmann::json call(vvt::client::HttpClient& client, const std::string& method,
                      const std::string& path, const nlohmann::json& body = nullptr);
  nlohmann::json wait_job(vvt::client::HttpClient& client, long long job_id);
  nlohmann::json wait_experiment(vvt::client::HttpClient& client, long long experiment_id,
                                 long long bench_id, const std::string& what);
  void set_operating_point(vvt::client::HttpClient& client, const Bench& bench,
                           const CampaignPoint& point);
  long long deploy(vvt::client::HttpClient& client, const Bench& bench, long long controller_id);

  Connect connect_;
  CampaignOptions options_;
  std::ostream& progress_;
  std::unique_ptr<vvt::client::HttpClient> client_;  // the main thread's
  long long id_ = 0;
  long long family_id_ = 0;
  nlohmann::json steps_;  // as read at start (resume)
  std::mutex mutex_;      // progress output and step counter across bench threads
  int step_ = 0, total_ = 0;
};

}  // namespace vvtctl
