#pragma once
// One vvt-server replica the agent may connect to, from --server ws://HOST:PORT[/PATH], and the
// parsing of --server's list form (comma-separated, the flag repeated, or both).

#include <stdexcept>
#include <string>
#include <vector>

namespace vvt::agent {

struct ServerUrl {
  std::string host, port;
  std::string path = "/api/v1/agents/connect";
  std::string text() const { return "ws://" + host + ":" + port + path; }
  bool operator==(const ServerUrl&) const = default;
};

// Throws std::invalid_argument saying what is wrong with the URL (the caller names the flag).
ServerUrl parse_server_url(const std::string& url);

// Every --server value in order, each a comma-separated list: the replicas in the order the agent
// tries them. Throws std::invalid_argument naming the empty, malformed or repeated entry.
std::vector<ServerUrl> parse_server_list(const std::vector<std::string>& values);

}  // namespace vvt::agent
