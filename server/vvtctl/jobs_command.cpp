// vvtctl jobs: submit identify/design/analyze jobs, follow them, cancel, re-run.

#include <chrono>
#include <iostream>
#include <map>
#include <thread>

#include "commands.hpp"
#include "online.hpp"
#include "usage.hpp"

namespace vvtctl {

using nlohmann::json;

namespace {

const std::string kUsage = synopsis("jobs");

// Polls until the job has finished; prints the final job JSON. Exit 0 only if it succeeded.
int wait_for(vvt::client::HttpClient& client, const std::string& id, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));
  auto delay = std::chrono::milliseconds(20);
  while (true) {
    auto r = client.get("/api/v1/jobs/" + id);
    if (!r.ok()) return print_response(r);
    const json job = r.json();
    const std::string status = job.value("status", "");
    if (status == "succeeded" || status == "failed" || status == "cancelled") {
      std::cout << job.dump(2) << "\n";
      if (status != "succeeded") {
        std::cerr << "job " << id << " " << status << ": " << job.value("error", json("")).dump()
                  << "\n";
      }
      return status == "succeeded" ? 0 : 1;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      std::cerr << "job " << id << " still " << status << " after " << timeout_s << " s\n";
      return 1;
    }
    std::this_thread::sleep_for(delay);
    delay = std::min(delay * 2, std::chrono::milliseconds(500));
  }
}

}  // namespace

int jobs_command(Args raw) {
  ParsedArguments args(raw,
                       online_options({"limit", "offset", "status", "kind", "experiment", "model",
                                       "controller", "family", "campaign", "name", "params",
                                       "timeout", "time-limit", "idempotency-key"}),
                       {"wait"});
  auto client = connect(args);
  const std::string action = action_of(args, kUsage);
  const double timeout = args.number("timeout").value_or(600.0);
  if (action == "list") {
    return print_response(client->get("/api/v1/jobs" + query_string(args, {{"limit", "limit"},
                                                                           {"offset", "offset"},
                                                                           {"status", "status"},
                                                                           {"kind", "kind"}})));
  }
  if (action == "get") return print_response(client->get("/api/v1/jobs/" + id_of(args, kUsage)));
  if (action == "wait") return wait_for(*client, id_of(args, kUsage), timeout);
  if (action == "cancel") {
    return print_response(
        client->request("POST", "/api/v1/jobs/" + id_of(args, kUsage) + "/cancel"));
  }
  if (action == "rerun" || action == "submit") {
    vvt::client::HttpResponse r;
    if (action == "rerun") {
      r = client->request("POST", "/api/v1/jobs/" + id_of(args, kUsage) + "/rerun");
    } else {
      auto kind = args.value("kind");
      if (!kind) throw UsageError("--kind is required; usage: " + kUsage);
      json body = {{"kind", *kind}};
      if (auto v = args.integer("experiment")) body["experiment_id"] = *v;
      if (auto v = args.integer("model")) body["model_id"] = *v;
      if (auto v = args.integer("controller")) body["controller_id"] = *v;
      if (auto v = args.integer("family")) body["family_id"] = *v;
      if (auto v = args.integer("campaign")) body["campaign_id"] = *v;
      if (auto v = args.value("name")) body["name"] = *v;
      if (auto v = args.value("params")) {
        body["params"] = json::parse(*v, nullptr, false);
        if (body["params"].is_discarded()) throw UsageError("--params is not valid JSON");
      }
      if (auto v = args.integer("time-limit")) body["time_limit_s"] = *v;
      // A retry with the same key (after a lost answer) gets the first job back, not a second.
      std::map<std::string, std::string> headers;
      if (auto v = args.value("idempotency-key")) headers["Idempotency-Key"] = *v;
      r = client->request("POST", "/api/v1/jobs", body.dump(), "application/json", headers);
    }
    if (!r.ok() || !args.has("wait")) return print_response(r);
    return wait_for(*client, std::to_string(r.json()["id"].get<long long>()), timeout);
  }
  throw UsageError("unknown action '" + action + "'; usage: " + kUsage);
}

}  // namespace vvtctl
