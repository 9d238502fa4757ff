#include "server_url.hpp"

#include <algorithm>

namespace vvt::agent {

ServerUrl parse_server_url(const std::string& url) {
  if (url.rfind("ws://", 0) != 0) throw std::invalid_argument("must start with ws://");
  const std::string rest = url.substr(5);
  const auto slash = rest.find('/');
  ServerUrl out;
  if (slash != std::string::npos) out.path = rest.substr(slash);
  const std::string authority = rest.substr(0, slash);
  const auto colon = authority.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == authority.size()) {
    throw std::invalid_argument("needs HOST:PORT");
  }
  out.host = authority.substr(0, colon);
  out.port = authority.substr(colon + 1);
  const bool digits =
      out.port.size() <= 5 && out.port.find_first_not_of("0123456789") == std::string::npos;
  if (!digits || std::stoi(out.port) < 1 || std::stoi(out.port) > 65535) {
    throw std::invalid_argument("port must be within 1..65535");
  }
  return out;
}

std::vector<ServerUrl> parse_server_list(const std::vector<std::string>& values) {
  std::vector<ServerUrl> out;
  std::size_t position = 0;
  for (const auto& value : values) {
    std::size_t begin = 0;
    while (true) {
      const auto comma = value.find(',', begin);
      std::string entry =
          value.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
      // "ws://a:1, ws://b:2" is meant as two entries: spaces around one are not part of it.
      entry.erase(0, entry.find_first_not_of(' '));
      entry.erase(entry.find_last_not_of(' ') + 1);
      ++position;
      std::string where = "entry ";
      where += std::to_string(position);
      if (entry.empty()) throw std::invalid_argument(where + " of '" + value + "' is empty");
      try {
        ServerUrl url = parse_server_url(entry);
        if (std::find(out.begin(), out.end(), url) != out.end()) {
          throw std::invalid_argument("is listed twice");
        }
        out.push_back(std::move(url));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(where + " '" + entry + "' " + e.what());
      }
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
  }
  if (out.empty()) throw std::invalid_argument("lists no server");
  return out;
}

}  // namespace vvt::agent
