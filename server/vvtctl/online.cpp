#include "online.hpp"

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

namespace vvtctl {

std::set<std::string> online_options(std::initializer_list<std::string> extra) {
  std::set<std::string> out = {"server", "token"};
  out.insert(extra.begin(), extra.end());
  return out;
}

std::string server_url(const ParsedArguments& args) {
  std::string server = "http://127.0.0.1:8080";
  if (const char* env = std::getenv("VVT_SERVER")) server = env;
  if (auto v = args.value("server")) server = *v;
  return server;
}

std::string path_prefix(const std::string& url) {
  const auto scheme = url.find("://");
  const auto slash = url.find('/', scheme == std::string::npos ? 0 : scheme + 3);
  if (slash == std::string::npos) return "";
  std::string prefix = url.substr(slash);
  while (!prefix.empty() && prefix.back() == '/') prefix.pop_back();
  return prefix;
}

std::unique_ptr<vvt::client::HttpClient> connect(const ParsedArguments& args) {
  const std::string server = server_url(args);
  std::string token;
  if (const char* env = std::getenv("VVT_TOKEN")) token = env;
  if (auto v = args.value("token")) token = *v;
  return std::make_unique<vvt::client::HttpClient>(server, token);
}

int print_response(const vvt::client::HttpResponse& response) {
  if (response.ok()) {
    if (response.status == 204) {
      std::cout << "{}\n";
      return 0;
    }
    auto j = nlohmann::json::parse(response.body, nullptr, false);
    if (j.is_discarded()) {
      std::cout << response.body;
    } else {
      std::cout << j.dump(2) << "\n";
    }
    return 0;
  }
  auto j = nlohmann::json::parse(response.body, nullptr, false);
  std::string detail = response.body;
  if (!j.is_discarded() && j.is_object()) {
    detail = j.value("detail", j.value("title", response.body));
    if (j.contains("field")) detail += " (field " + j["field"].get<std::string>() + ")";
  }
  std::cerr << "HTTP " << response.status << ": " << detail << "\n";
  return 1;
}

std::string query_string(const ParsedArguments& args,
                         std::initializer_list<std::pair<const char*, const char*>> mapping) {
  std::string out;
  for (const auto& [option, parameter] : mapping) {
    if (auto v = args.value(option)) {
      // Appended piece by piece: "?" + std::string(...) trips GCC 12's -Wrestrict at -O3.
      out += out.empty() ? '?' : '&';
      out += parameter;
      out += '=';
      out += vvt::client::url_encode(*v);
    }
  }
  return out;
}

std::string action_of(const ParsedArguments& args, const std::string& usage) {
  if (args.positional().empty()) throw UsageError("missing action; usage: " + usage);
  return args.positional()[0];
}

std::string id_of(const ParsedArguments& args, const std::string& usage) {
  if (args.positional().size() < 2) throw UsageError("missing id; usage: " + usage);
  const std::string& id = args.positional()[1];
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw UsageError("'" + id + "' is not an id (a positive integer)");
  }
  return id;
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace vvtctl
