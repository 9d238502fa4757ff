#pragma once
// The (METHOD, path) operations listed under `paths:` of an OpenAPI YAML text (api/openapi.yaml is
// written with two-space path keys and four-space method keys).

#include <cctype>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <utility>

namespace vvt::testing {

inline std::set<std::pair<std::string, std::string>> documented_operations(
    const std::string& yaml) {
  std::set<std::pair<std::string, std::string>> out;
  std::istringstream in(yaml);
  std::string line, current;
  bool in_paths = false;
  const std::regex path_line(R"(^  (/[^:\s]*):\s*$)");
  const std::regex method_line(R"(^    (get|put|post|delete|patch|head|options):)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (line == "paths:") {
      in_paths = true;
      continue;
    }
    if (!in_paths) continue;
    if (!line.empty() && line[0] != ' ' && line[0] != '#') break;  // next top-level key
    if (std::regex_search(line, m, path_line)) {
      current = m[1];
    } else if (!current.empty() && std::regex_search(line, m, method_line)) {
      std::string method = m[1];
      for (auto& c : method) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      out.emplace(method, current);
    }
  }
  return out;
}

}  // namespace vvt::testing
