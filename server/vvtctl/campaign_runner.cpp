#include "campaign_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iterator>
#include <sstream>
#include <thread>

#include "arguments.hpp"

namespace vvtctl {

using nlohmann::json;
using vvt::client::HttpClient;

namespace {

// Identification (paper §5.1, Table 2): closed loop with P gain 0.1 V/deg, inverse PRBS of order
// 13 around 14 +- 12 deg, one period (81.9 s); 1000 rpm at 45 psi and 1500 rpm (nominal) at 60.
constexpr CampaignPoint kIdentifyPoints[] = {{1000, 45}, {1500, 60}};
const json kPrbsPlan = {{"kind", "prbs_id"},     {"kp", 0.1},           {"prbs_order", 13},
                        {"amplitude_deg", 12.0}, {"nominal_deg", 14.0}, {"periods", 1},
                        {"settle_s", 2.0}};

// The designs on the nominal model: the PI baseline (Eq. 26) and the OCC designs with the
// output-variance bounds of Eq. 29-31.
struct CampaignDesign {
  const char* label;
  const char* params;
};
constexpr CampaignDesign kDesigns[] = {
    {"pi", R"({"variant":"pi"})"},
    {"single", R"({"variant":"single","domain":"continuous","wp":1,"v":0.01,"r":[1],"ybar":50})"},
    {"integrator",
     R"({"variant":"integrator","domain":"continuous","wp":1,"v":0.01,"r":[1],"ybar":10})"},
    {"dual_input",
     R"({"variant":"dual_input","domain":"continuous","wp":1,"v":0.01,"r":[1,20],"ybar":200})"},
};
// Table 3 compares the PI with the dual-input OCC (Eq. 31).
constexpr CampaignDesign kStepTested[] = {{"pi", "pi"}, {"occ", "dual_input"}};

std::string campaign_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string point_key(const CampaignPoint& p) {
  return campaign_number(p.rpm) + ":" + campaign_number(p.oil_psi);
}

std::string point_name(const CampaignPoint& p) {
  return campaign_number(p.rpm) + " rpm " + campaign_number(p.oil_psi) + " psi";
}

long long answer_id(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number_integer()) {
    throw std::runtime_error(std::string("the server's answer has no ") + key + ": " + j.dump());
  }
  return j[key].get<long long>();
}

using CampaignClock = std::chrono::steady_clock;

}  // namespace

std::vector<CampaignPoint> table3_points() {
  std::vector<CampaignPoint> out;
  for (double psi : {45.0, 60.0}) {
    for (double rpm : {900.0, 1200.0, 1500.0, 1800.0}) out.push_back({rpm, psi});
  }
  return out;
}

std::vector<CampaignPoint> parse_points(const std::string& text) {
  if (text == "all") return table3_points();
  std::vector<CampaignPoint> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const auto colon = item.find(':');
    if (colon == std::string::npos) {
      throw UsageError("--points: '" + item + "' is not RPM:PSI (e.g. 1500:60)");
    }
    const double rpm = parse_number(item.substr(0, colon), "--points rpm");
    const double psi = parse_number(item.substr(colon + 1), "--points psi");
    if (rpm < 300 || rpm > 8000 || psi <= 0 || psi > 150) {
      throw UsageError("--points: " + item + " is outside 300-8000 rpm, 0-150 psi");
    }
    out.push_back({rpm, psi});
  }
  if (out.empty()) throw UsageError("--points lists no operating point");
  return out;
}

CampaignRunner::CampaignRunner(Connect connect, CampaignOptions options, std::ostream& progress)
    : connect_(std::move(connect)), options_(std::move(options)), progress_(progress) {}

json CampaignRunner::call(HttpClient& client, const std::string& method, const std::string& path,
                          const json& body) {
  const auto r = body.is_null() ? client.request(method, path)
                                : client.request(method, path, body.dump(), "application/json");
  if (r.ok()) return r.body.empty() ? json::object() : r.json();
  std::string detail = r.body;
  if (const json p = json::parse(r.body, nullptr, false); p.is_object() && p.contains("detail")) {
    detail = p["detail"].get<std::string>();
  }
  throw std::runtime_error(method + " " + path + ": HTTP " + std::to_string(r.status) + ": " +
                           detail);
}

void CampaignRunner::announce(const std::string& what) {
  std::lock_guard lock(mutex_);
  ++step_;
  progress_ << "[" << step_ << "/" << total_ << "] " << what << std::endl;
}

std::optional<json> CampaignRunner::done(const std::string& key) {
  std::lock_guard lock(mutex_);
  if (steps_.contains(key) && steps_[key].value("status", "") == "done") {
    return steps_[key]["result"];
  }
  return std::nullopt;
}

std::optional<json> CampaignRunner::started(const std::string& key) {
  std::lock_guard lock(mutex_);
  if (steps_.contains(key) && steps_[key].value("status", "") == "started") {
    return steps_[key]["result"];
  }
  return std::nullopt;
}

std::optional<json> CampaignRunner::resumable(HttpClient& client, const std::string& key) {
  const auto s = started(key);
  if (!s || !s->contains("experiment_id")) return std::nullopt;
  const json e = call(client, "GET", "/api/v1/experiments/" + (*s)["experiment_id"].dump());
  if (e["status"] == "complete" || e["status"] == "running") return s;
  return std::nullopt;  // failed or stopped: redo it
}

void CampaignRunner::record(HttpClient& client, const std::string& key, const std::string& status,
                            const json& result) {
  call(client, "PUT", "/api/v1/campaigns/" + std::to_string(id_) + "/steps/" + key,
       {{"status", status}, {"result", result}});
  std::lock_guard lock(mutex_);
  steps_[key] = {{"status", status}, {"result", result}};
}

json CampaignRunner::wait_job(HttpClient& client, long long job_id) {
  const auto deadline = CampaignClock::now() + std::chrono::duration<double>(options_.timeout_s);
  while (true) {
    json job = call(client, "GET", "/api/v1/jobs/" + std::to_string(job_id));
    const std::string status = job.value("status", "");
    if (status == "succeeded") return job;
    if (status == "failed" || status == "cancelled") {
      throw std::runtime_error("job " + std::to_string(job_id) + " " + status + ": " +
                               job.value("error", json("")).dump());
    }
    if (CampaignClock::now() > deadline) {
      throw std::runtime_error("job " + std::to_string(job_id) + " still " + status + " after " +
                               campaign_number(options_.timeout_s) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

json CampaignRunner::wait_experiment(HttpClient& client, long long experiment_id,
                                     long long bench_id, const std::string& what) {
  const auto deadline = CampaignClock::now() + std::chrono::duration<double>(options_.timeout_s);
  int last_decile = -1;
  while (true) {
    json e = call(client, "GET", "/api/v1/experiments/" + std::to_string(experiment_id));
    const std::string status = e.value("status", "");
    if (status == "complete") return e;
    if (status != "running" && status != "pending") {
      throw std::runtime_error(what + ": experiment " + std::to_string(experiment_id) + " " +
                               status + ": " + e.value("error", json("")).dump());
    }
    // The running experiment's progress, as its agent reports it.
    const json live = call(client, "GET", "/api/v1/benches/" + std::to_string(bench_id))["live"];
    if (live["status"].is_object() && live["status"]["experiment_id"] == experiment_id) {
      const int decile = static_cast<int>(std::floor(10 * live["status"].value("progress", 0.0)));
      if (decile > last_decile && decile < 10) {
        std::lock_guard lock(mutex_);
        progress_ << "       " << what << ": experiment " << experiment_id << " " << 10 * decile
                  << " %" << std::endl;
        last_decile = decile;
      }
    }
    if (CampaignClock::now() > deadline) {
      throw std::runtime_error(what + ": experiment " + std::to_string(experiment_id) +
                               " still running after " + campaign_number(options_.timeout_s) +
                               " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
}

void CampaignRunner::set_operating_point(HttpClient& client, const Bench& bench,
                                         const CampaignPoint& point) {
  const std::string path = "/api/v1/benches/" + std::to_string(bench.id);
  call(client, "POST", path + "/operating-point", {{"rpm", point.rpm}, {"oil_psi", point.oil_psi}});
  // The experiment's metadata takes the bench's reported operating point: wait for the agent's
  // status (sent every second) to show the new one.
  const auto deadline = CampaignClock::now() + std::chrono::seconds(15);
  while (CampaignClock::now() < deadline) {
    const json status = call(client, "GET", path)["live"]["status"];  // null before the first
    const json op = status.is_object() ? status.value("operating_point", json()) : json();
    if (op.is_object() && std::abs(op.value("rpm", 0.0) - point.rpm) < 1e-9 &&
        std::abs(op.value("oil_psi", 0.0) - point.oil_psi) < 1e-9) {
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  throw std::runtime_error("bench " + bench.name + " did not report " + point_name(point) +
                           " within 15 s");
}

long long CampaignRunner::deploy(HttpClient& client, const Bench& bench, long long controller_id) {
  const json d =
      call(client, "POST", "/api/v1/controllers/" + std::to_string(controller_id) + "/deploy",
           {{"bench_id", bench.id}, {"family_id", family_id_}});
  const long long deployment_id = answer_id(d, "id");
  const auto deadline = CampaignClock::now() + std::chrono::seconds(30);
  while (CampaignClock::now() < deadline) {
    const json now = call(client, "GET", "/api/v1/deployments/" + std::to_string(deployment_id));
    const std::string status = now.value("status", "");
    if (status == "active") return deployment_id;
    if (status == "failed") {
      throw std::runtime_error("deployment " + std::to_string(deployment_id) +
                               " failed: " + now.dump());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  throw std::runtime_error("deployment " + std::to_string(deployment_id) +
                           " not acknowledged within 30 s");
}

void CampaignRunner::create_or_resume() {
  if (options_.resume_id) {
    id_ = *options_.resume_id;
    const json c = call(*client_, "GET", "/api/v1/campaigns/" + std::to_string(id_));
    steps_ = c["steps"];
    const json& config = c["config"];
    // A resumed campaign keeps the options it was started with.
    if (config.contains("points")) {
      options_.points.clear();
      for (const auto& p : config["points"])
        options_.points.push_back({p[0].get<double>(), p[1].get<double>()});
    }
    options_.hold_s = config.value("hold_s", options_.hold_s);
    progress_ << "resuming campaign " << id_ << " (" << c["name"].get<std::string>() << ")"
              << std::endl;
  } else {
    json points = json::array();
    for (const auto& p : options_.points) points.push_back({p.rpm, p.oil_psi});
    const json c = call(
        *client_, "POST", "/api/v1/campaigns",
        {{"name", options_.name}, {"config", {{"points", points}, {"hold_s", options_.hold_s}}}});
    id_ = answer_id(c, "id");
    steps_ = json::object();
    progress_ << "campaign " << id_ << " (" << options_.name << ")" << std::endl;
  }
  total_ = 1 + 2 + 1 + 2 * static_cast<int>(std::size(kDesigns)) +
           2 * static_cast<int>(options_.points.size()) + 1;
}

std::vector<CampaignRunner::Bench> CampaignRunner::benches() {
  const json list = call(*client_, "GET", "/api/v1/benches?limit=1000");
  std::vector<Bench> out;
  for (const auto& b : list["items"]) {
    const long long id = b["id"].get<long long>();
    const bool wanted = options_.benches.empty()
                            ? b["driver"] == "sim"
                            : std::find(options_.benches.begin(), options_.benches.end(), id) !=
                                  options_.benches.end();
    if (!wanted) continue;
    if (!b["live"].value("connected", false)) {
      if (!options_.benches.empty()) {
        throw std::runtime_error("bench " + std::to_string(id) + " has no agent connected");
      }
      continue;
    }
    if (b["driver"] != "sim") {
      throw std::runtime_error("bench " + std::to_string(id) +
                               " is not simulated: its operating point cannot be commanded");
    }
    out.push_back({id, b["name"].get<std::string>()});
  }
  if (out.empty()) throw std::runtime_error("no simulated bench with an agent connected");
  return out;
}

void CampaignRunner::identify(const Bench& bench, const CampaignPoint& point, bool nominal) {
  const std::string key = "identify:" + point_key(point);
  if (done(key)) return announce("identify " + point_name(point) + ": done before");
  auto client = connect_();
  const std::string what = "identify " + point_name(point) + " on " + bench.name;
  long long experiment_id = 0;
  if (auto s = resumable(*client, key)) experiment_id = (*s)["experiment_id"].get<long long>();
  if (experiment_id == 0) {
    set_operating_point(*client, bench, point);
    const json e =
        call(*client, "POST", "/api/v1/benches/" + std::to_string(bench.id) + "/experiments",
             {{"plan", kPrbsPlan},
              {"name", "PRBS " + point_name(point) + ", campaign " + std::to_string(id_)}});
    experiment_id = answer_id(e, "id");
    record(*client, key, "started", {{"experiment_id", experiment_id}, {"bench_id", bench.id}});
  }
  wait_experiment(*client, experiment_id, bench.id, what);
  const json model =
      wait_job(*client, answer_id(call(*client, "POST", "/api/v1/jobs",
                                       {{"kind", "identify"},
                                        {"experiment_id", experiment_id},
                                        {"family_id", family_id_},
                                        {"name", "G" + campaign_number(point.rpm) + " (campaign " +
                                                     std::to_string(id_) + ")"},
                                        {"params", {{"order", 2}}}}),
                                  "id"));
  // As in the paper: the 4th-order model from the output covariances carries the engine-cycle
  // mode at rpm/120 Hz; removing it leaves a plant like the 2nd-order one.
  const json model4 = wait_job(
      *client,
      answer_id(
          call(*client, "POST", "/api/v1/jobs",
               {{"kind", "identify"},
                {"experiment_id", experiment_id},
                {"name",
                 "G" + campaign_number(point.rpm) + "_4 (campaign " + std::to_string(id_) + ")"},
                {"params",
                 {{"order", 4}, {"covariance", "data"}, {"remove_mode_hz", point.rpm / 120.0}}}}),
          "id"));
  const json result = {{"experiment_id", experiment_id},
                       {"bench_id", bench.id},
                       {"model_id", model["result"]["model_id"]},
                       {"model4_id", model4["result"]["model_id"]},
                       {"nominal", nominal}};
  record(*client, key, "done", result);
  std::lock_guard lock(mutex_);
  ++step_;
  progress_ << "[" << step_ << "/" << total_ << "] " << what << ": experiment " << experiment_id
            << " -> model " << result["model_id"] << ", 4th order " << result["model4_id"]
            << std::endl;
}

void CampaignRunner::design_all() {
  long long nominal_model = 0;
  for (const auto& p : kIdentifyPoints) {
    if (p.rpm == 1500) nominal_model = answer_id(*done("identify:" + point_key(p)), "model_id");
  }
  if (!done("nominal")) {
    call(*client_, "PUT", "/api/v1/families/" + std::to_string(family_id_) + "/nominal",
         {{"model_id", nominal_model}});
    record(*client_, "nominal", "done", {{"model_id", nominal_model}});
  }
  announce("nominal model " + std::to_string(nominal_model));
  for (const auto& d : kDesigns) {
    const std::string key = std::string("design:") + d.label;
    if (!done(key)) {
      const json job =
          wait_job(*client_, answer_id(call(*client_, "POST", "/api/v1/jobs",
                                            {{"kind", "design"},
                                             {"model_id", nominal_model},
                                             {"name", std::string(d.label) + " (campaign " +
                                                          std::to_string(id_) + ")"},
                                             {"params", json::parse(d.params)}}),
                                       "id"));
      const json result = {{"controller_id", job["result"]["controller_id"]},
                           {"job_id", job["id"]}};
      record(*client_, key, "done", result);
    }
    announce(std::string("design ") + d.label + ": controller " +
             (*done(key))["controller_id"].dump());
  }
  // Pre-deploy validation of each design on every model of the family (a dry run).
  for (const auto& d : kDesigns) {
    const std::string key = std::string("validate:") + d.label;
    const long long controller_id =
        answer_id(*done(std::string("design:") + d.label), "controller_id");
    const json v =
        call(*client_, "POST", "/api/v1/controllers/" + std::to_string(controller_id) + "/validate",
             {{"family_id", family_id_}});
    const json result = {
        {"controller_id", controller_id}, {"passed", v["passed"]}, {"failure", v["failure"]}};
    record(*client_, key, "done", result);
    announce(std::string("validate ") + d.label + " on the family: " +
             (v["passed"].get<bool>() ? std::string("passed")
                                      : "refused (" + v["failure"].get<std::string>() + ")"));
  }
}

void CampaignRunner::step_test(HttpClient& client, const Bench& bench, const CampaignPoint& point,
                               const std::string& label, long long controller_id) {
  const std::string key = "step:" + point_key(point) + ":" + label;
  const std::string what = "step test " + label + " at " + point_name(point) + " on " + bench.name;
  if (done(key)) return announce(what + ": done before");
  json result = {{"bench_id", bench.id}, {"controller_id", controller_id}};
  long long experiment_id = 0;
  if (auto s = resumable(client, key)) {
    result = *s;
    experiment_id = (*s)["experiment_id"].get<long long>();
  }
  if (experiment_id == 0) {
    set_operating_point(client, bench, point);
    result["deployment_id"] = deploy(client, bench, controller_id);
    const json plan = {{"kind", "step_test"},
                       {"steps_deg", {0.0, 20.0, 0.0}},
                       {"hold_s", options_.hold_s},
                       {"settle_s", 1.0}};
    const json e =
        call(client, "POST", "/api/v1/benches/" + std::to_string(bench.id) + "/experiments",
             {{"plan", plan},
              {"name",
               "step " + label + " " + point_name(point) + ", campaign " + std::to_string(id_)}});
    experiment_id = answer_id(e, "id");
    result["experiment_id"] = experiment_id;
    record(client, key, "started", result);
  }
  wait_experiment(client, experiment_id, bench.id, what);
  record(client, key, "done", result);
  announce(what + ": experiment " + std::to_string(experiment_id));
}

void CampaignRunner::step_tests(const Bench& bench, const std::vector<CampaignPoint>& points) {
  auto client = connect_();
  for (const auto& point : points) {
    for (const auto& s : kStepTested) {
      const auto design = done(std::string("design:") + s.params);
      const auto validation = done(std::string("validate:") + s.params);
      if (!validation || !(*validation)["passed"].get<bool>()) {
        announce(std::string("step test ") + s.label + " at " + point_name(point) +
                 ": skipped, the design was refused by validation");
        continue;
      }
      step_test(*client, bench, point, s.label, answer_id(*design, "controller_id"));
    }
  }
}

void CampaignRunner::compare() {
  const json job = wait_job(*client_, answer_id(call(*client_, "POST", "/api/v1/jobs",
                                                     {{"kind", "compare"}, {"campaign_id", id_}}),
                                                "id"));
  record(*client_, "compare", "done", {{"job_id", job["id"]}});
  announce("comparison: job " + job["id"].dump() + ", report /api/v1/campaigns/" +
           std::to_string(id_) + "/report");
}

// Runs fn(i) for every i on its own thread; rethrows the first failure after all have ended.
template <class F>
void in_parallel(std::size_t n, F fn) {
  std::vector<std::exception_ptr> errors(n);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < n; ++i) {
    threads.emplace_back([&, i] {
      try {
        fn(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

long long CampaignRunner::run() {
  client_ = connect_();
  create_or_resume();
  const std::vector<Bench> fleet = benches();
  {
    std::string names;
    for (const auto& b : fleet) names += (names.empty() ? "" : ", ") + b.name;
    progress_ << "benches: " << names << std::endl;
  }

  if (auto f = done("family")) {
    family_id_ = answer_id(*f, "family_id");
  } else {
    const json family = call(*client_, "POST", "/api/v1/families",
                             {{"name", options_.name.empty() ? "campaign " + std::to_string(id_)
                                                             : options_.name + " (campaign " +
                                                                   std::to_string(id_) + ")"}});
    family_id_ = answer_id(family, "id");
    record(*client_, "family", "done", {{"family_id", family_id_}});
  }
  announce("family " + std::to_string(family_id_));

  // The two identification experiments run at once when there are two benches.
  const std::size_t n_ident = std::size(kIdentifyPoints);
  auto identify_one = [&](std::size_t i) {
    identify(fleet[i % fleet.size()], kIdentifyPoints[i], kIdentifyPoints[i].rpm == 1500);
  };
  if (fleet.size() >= n_ident) {
    in_parallel(n_ident, identify_one);
  } else {
    for (std::size_t i = 0; i < n_ident; ++i) identify_one(i);
  }

  design_all();

  // Step tests: the operating points dealt out to the benches, each bench working through its
  // share while the others do theirs.
  std::vector<std::vector<CampaignPoint>> share(fleet.size());
  for (std::size_t i = 0; i < options_.points.size(); ++i) {
    share[i % fleet.size()].push_back(options_.points[i]);
  }
  in_parallel(fleet.size(), [&](std::size_t i) { step_tests(fleet[i], share[i]); });

  compare();
  return id_;
}

json CampaignRunner::report() {
  return call(*client_, "GET", "/api/v1/campaigns/" + std::to_string(id_) + "/report");
}

}  // namespace vvtctl
