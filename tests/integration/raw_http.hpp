#pragma once
// Sends raw bytes to a port and reads the answer: for requests a well-behaved client cannot make
// (unnormalised targets, a Content-Length over the limit without sending the body).

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <regex>
#include <string>

namespace vvt::integration {

struct RawResponse {
  int status = 0;
  std::string head;
  std::string body;
};

inline RawResponse raw_http(int port, const std::string& request) {
  RawResponse out;
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{120, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return out;
  }
  size_t sent = 0;
  while (sent < request.size()) {
    const auto n = send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<size_t>(n);
  }
  std::string data;
  char buffer[4096];
  while (true) {
    const auto n = recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    data.append(buffer, static_cast<size_t>(n));
    // Stop once a complete response (by Content-Length) has arrived.
    const auto end = data.find("\r\n\r\n");
    if (end == std::string::npos) continue;
    std::smatch m;
    const std::string head = data.substr(0, end);
    if (std::regex_search(head, m, std::regex(R"(Content-Length: (\d+))", std::regex::icase))) {
      if (data.size() >= end + 4 + std::stoul(m[1])) break;
    }
  }
  close(fd);
  const auto end = data.find("\r\n\r\n");
  out.head = data.substr(0, end);
  if (end != std::string::npos) out.body = data.substr(end + 4);
  std::smatch m;
  if (std::regex_search(out.head, m, std::regex(R"(^HTTP/1\.[01] (\d{3}))")))
    out.status = std::stoi(m[1]);
  return out;
}

}  // namespace vvt::integration
