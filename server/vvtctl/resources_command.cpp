// Online verbs for the simple resources: benches, experiments, models, families, controllers,
// tokens, health. (jobs has its own file: it waits.)

#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "online.hpp"
#include "usage.hpp"

namespace vvtctl {

using nlohmann::json;

namespace {

// list / get ID / delete ID, common to every resource. Returns -1 if the action is not one of them.
int common_action(vvt::client::HttpClient& client, const ParsedArguments& args,
                  const std::string& collection, const std::string& usage,
                  std::initializer_list<std::pair<const char*, const char*>> filters) {
  const std::string action = action_of(args, usage);
  if (action == "list") {
    std::string q = query_string(args, {{"limit", "limit"}, {"offset", "offset"}});
    std::string f = query_string(args, filters);
    if (!f.empty()) {  // piecewise: "?" + std::string trips GCC 12's -Wrestrict at -O3
      q += q.empty() ? '?' : '&';
      q.append(f, 1);
    }
    return print_response(client.get(collection + q));
  }
  if (action == "get") return print_response(client.get(collection + "/" + id_of(args, usage)));
  if (action == "delete") return print_response(client.del(collection + "/" + id_of(args, usage)));
  return -1;
}

int unknown(const std::string& action, const std::string& usage) {
  throw UsageError("unknown action '" + action + "'; usage: " + usage);
}

}  // namespace

int benches_command(Args raw) {
  const std::string usage = synopsis("benches");
  ParsedArguments args(raw,
                       online_options({"limit", "offset", "name", "driver", "description", "rpm",
                                       "oil-psi", "oil-temp"}),
                       {});
  auto client = connect(args);
  if (int rc = common_action(*client, args, "/api/v1/benches", usage, {}); rc >= 0) return rc;
  const std::string action = action_of(args, usage);
  if (action == "create") {
    json body = {{"name", args.value("name").value_or("")}};
    if (auto d = args.value("driver")) body["driver"] = *d;
    if (auto d = args.value("description")) body["description"] = *d;
    return print_response(client->post_json("/api/v1/benches", body));
  }
  if (action == "stop") {
    return print_response(
        client->post_json("/api/v1/benches/" + id_of(args, usage) + "/stop", json::object()));
  }
  if (action == "faults") {
    return print_response(client->get("/api/v1/benches/" + id_of(args, usage) + "/faults"));
  }
  if (action == "operating-point") {
    json body = json::object();
    if (auto v = args.number("rpm")) body["rpm"] = *v;
    if (auto v = args.number("oil-psi")) body["oil_psi"] = *v;
    if (auto v = args.number("oil-temp")) body["oil_temp_c"] = *v;
    return print_response(
        client->post_json("/api/v1/benches/" + id_of(args, usage) + "/operating-point", body));
  }
  return unknown(action, usage);
}

int experiments_command(Args raw) {
  const std::string usage = synopsis("experiments");
  ParsedArguments args(raw,
                       online_options({"limit", "offset", "name", "bench-id", "format", "output",
                                       "bench", "plan", "seed", "kind", "status", "rpm-min",
                                       "rpm-max", "created-after", "created-before"}),
                       {});
  auto client = connect(args);
  if (int rc = common_action(*client, args, "/api/v1/experiments", usage,
                             {{"bench-id", "bench_id"},
                              {"kind", "kind"},
                              {"status", "status"},
                              {"rpm-min", "rpm_min"},
                              {"rpm-max", "rpm_max"},
                              {"created-after", "created_after"},
                              {"created-before", "created_before"}});
      rc >= 0) {
    return rc;
  }
  const std::string action = action_of(args, usage);
  if (action == "start") {
    const auto bench = args.value("bench");
    const auto plan = args.value("plan");
    if (!bench || !plan) throw UsageError("start needs --bench B and --plan; usage: " + usage);
    json body;
    // A plan kind alone starts it with its defaults (step_test: the bench's deployed controller).
    if (*plan == "prbs_id" || *plan == "step_test" || *plan == "open_loop") {
      body["plan"] = {{"kind", *plan}};
    } else {
      body["plan"] = json::parse(read_text_file(*plan), nullptr, false);
      if (body["plan"].is_discarded()) throw UsageError("--plan " + *plan + " is not JSON");
    }
    if (auto s = args.integer("seed")) body["seed"] = *s;
    if (auto n = args.value("name")) body["name"] = *n;
    return print_response(client->post_json("/api/v1/benches/" + *bench + "/experiments", body));
  }
  if (action == "import") {
    if (args.positional().size() < 2) throw UsageError("missing FILE.csv; usage: " + usage);
    const std::string csv = read_text_file(args.positional()[1]);
    const std::string q = query_string(args, {{"name", "name"}, {"bench-id", "bench_id"}});
    return print_response(client->post_csv("/api/v1/experiments" + q, csv));
  }
  if (action == "export") {
    const std::string format = args.value("format").value_or("csv");
    if (format != "csv" && format != "json") throw UsageError("--format must be csv or json");
    const std::string path = "/api/v1/experiments/" + id_of(args, usage) +
                             (format == "csv" ? "/samples.csv" : "/samples");
    auto r = client->get(path);
    if (!r.ok()) return print_response(r);
    if (auto out = args.value("output")) {
      std::ofstream file(*out, std::ios::binary);
      file << r.body;
      if (!file) throw std::runtime_error("cannot write '" + *out + "'");
      return 0;
    }
    std::cout << r.body;
    return 0;
  }
  return unknown(action, usage);
}

int models_command(Args raw) {
  const std::string usage = synopsis("models");
  ParsedArguments args(
      raw, online_options({"limit", "offset", "family-id", "experiment-id", "name", "kind"}), {});
  auto client = connect(args);
  if (int rc = common_action(*client, args, "/api/v1/models", usage,
                             {{"family-id", "family_id"}, {"experiment-id", "experiment_id"}});
      rc >= 0) {
    return rc;
  }
  const std::string action = action_of(args, usage);
  if (action == "create") {
    if (args.positional().size() < 2) throw UsageError("missing MODEL.json; usage: " + usage);
    json model = json::parse(read_text_file(args.positional()[1]));
    // Identification output carries extra members; the Model JSON core is what is entered.
    json body = {{"model", model}};
    if (auto v = args.value("name")) body["name"] = *v;
    if (auto v = args.value("kind")) body["kind"] = *v;
    if (auto v = args.integer("family-id")) body["family_id"] = *v;
    return print_response(client->post_json("/api/v1/models", body));
  }
  return unknown(action, usage);
}

int families_command(Args raw) {
  const std::string usage = synopsis("families");
  ParsedArguments args(raw,
                       online_options({"limit", "offset", "name", "description", "model", "f-lo-hz",
                                       "f-hi-hz", "points"}),
                       {});
  auto client = connect(args);
  const std::string base = "/api/v1/families";
  if (int rc = common_action(*client, args, base, usage, {}); rc >= 0) return rc;
  const std::string action = action_of(args, usage);
  if (action == "create") {
    json body = {{"name", args.value("name").value_or("")}};
    if (auto d = args.value("description")) body["description"] = *d;
    return print_response(client->post_json(base, body));
  }
  auto model = [&] {
    auto m = args.integer("model");
    if (!m) throw UsageError("--model M is required; usage: " + usage);
    return *m;
  };
  if (action == "add-model") {
    return print_response(
        client->post_json(base + "/" + id_of(args, usage) + "/models", {{"model_id", model()}}));
  }
  if (action == "remove-model") {
    return print_response(
        client->del(base + "/" + id_of(args, usage) + "/models/" + std::to_string(model())));
  }
  if (action == "nominal") {
    return print_response(
        client->put_json(base + "/" + id_of(args, usage) + "/nominal", {{"model_id", model()}}));
  }
  if (action == "bode") {
    const std::string q =
        query_string(args, {{"f-lo-hz", "f_lo_hz"}, {"f-hi-hz", "f_hi_hz"}, {"points", "points"}});
    return print_response(client->get(base + "/" + id_of(args, usage) + "/bode" + q));
  }
  return unknown(action, usage);
}

int controllers_command(Args raw) {
  const std::string usage = synopsis("controllers");
  ParsedArguments args(raw, online_options({"limit", "offset", "model-id", "bench", "family"}), {});
  auto client = connect(args);
  if (action_of(args, usage) == "deploy") {
    const auto bench = args.integer("bench");
    if (!bench) throw UsageError("deploy needs --bench B; usage: " + usage);
    json body = {{"bench_id", *bench}};
    if (auto f = args.integer("family")) body["family_id"] = *f;
    return print_response(
        client->post_json("/api/v1/controllers/" + id_of(args, usage) + "/deploy", body));
  }
  if (int rc =
          common_action(*client, args, "/api/v1/controllers", usage, {{"model-id", "model_id"}});
      rc >= 0) {
    return rc;
  }
  const std::string action = action_of(args, usage);
  if (action == "create") {
    if (args.positional().size() < 2) throw UsageError("missing BODY.json; usage: " + usage);
    return print_response(client->request(
        "POST", "/api/v1/controllers", read_text_file(args.positional()[1]), "application/json"));
  }
  return unknown(action, usage);
}

int tokens_command(Args raw) {
  const std::string usage = synopsis("tokens");
  ParsedArguments args(raw, online_options({"limit", "offset", "name", "role"}), {});
  auto client = connect(args);
  const std::string action = action_of(args, usage);
  if (action == "revoke")
    return print_response(client->del("/api/v1/tokens/" + id_of(args, usage)));
  if (action == "delete") throw UsageError("tokens are revoked, not deleted: tokens revoke ID");
  if (int rc = common_action(*client, args, "/api/v1/tokens", usage, {}); rc >= 0) return rc;
  if (action == "create") {
    return print_response(client->post_json(
        "/api/v1/tokens",
        {{"name", args.value("name").value_or("")}, {"role", args.value("role").value_or("")}}));
  }
  return unknown(action, usage);
}

int health_command(Args raw) {
  ParsedArguments args(raw, online_options({}), {});
  auto client = connect(args);
  return print_response(client->get("/api/v1/health"));
}

}  // namespace vvtctl
