#include "http_message.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <random>

namespace vvt::server {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

bool percent_decode(std::string_view in, std::string& out, bool plus_is_space) {
  out.clear();
  out.reserve(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    char c = in[i];
    if (c == '%') {
      if (i + 2 >= in.size()) return false;
      const int hi = hex_value(in[i + 1]);
      const int lo = hex_value(in[i + 2]);
      if (hi < 0 || lo < 0) return false;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (c == '+' && plus_is_space) {
      c = ' ';
    }
    if (c == '\0') return false;
    out.push_back(c);
  }
  return true;
}

std::string Request::header(const std::string& name) const {
  auto it = headers.find(name);
  return it == headers.end() ? std::string() : it->second;
}

std::string Request::media_type() const {
  std::string value = header("content-type");
  if (auto semi = value.find(';'); semi != std::string::npos) value.resize(semi);
  while (!value.empty() && std::isspace(static_cast<unsigned char>(value.back()))) value.pop_back();
  size_t start = 0;
  while (start < value.size() && std::isspace(static_cast<unsigned char>(value[start]))) ++start;
  return lower(value.substr(start));
}

std::string generate_request_id() {
  // A random prefix per process and a counter: unique within the process, and unlikely to repeat
  // across restarts or replicas.
  static const unsigned prefix = [] {
    std::random_device rd;
    return static_cast<unsigned>(rd());
  }();
  static std::atomic<std::uint64_t> counter{0};
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%08x%08llx", prefix,
                static_cast<unsigned long long>(counter.fetch_add(1) + 1));
  return buffer;
}

bool acceptable_request_id(std::string_view id) {
  if (id.empty() || id.size() > 128) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == ':' ||
           c == '-';
  });
}

Request make_request(std::string method, std::string target, std::string body,
                     std::map<std::string, std::string> headers) {
  Request req;
  req.method = std::move(method);
  req.target = std::move(target);
  req.body = std::move(body);
  for (auto& [name, value] : headers) req.headers[lower(name)] = value;
  if (auto it = req.headers.find("x-request-id");
      it != req.headers.end() && acceptable_request_id(it->second)) {
    req.id = it->second;
  } else {
    req.id = generate_request_id();
  }

  std::string_view t = req.target;
  std::string_view raw_path = t;
  std::string_view raw_query;
  if (auto q = t.find('?'); q != std::string_view::npos) {
    raw_path = t.substr(0, q);
    raw_query = t.substr(q + 1);
  }
  if (!percent_decode(raw_path, req.path, false)) req.target_valid = false;
  while (!raw_query.empty()) {
    auto amp = raw_query.find('&');
    std::string_view pair = raw_query.substr(0, amp);
    raw_query = amp == std::string_view::npos ? std::string_view() : raw_query.substr(amp + 1);
    if (pair.empty()) continue;
    auto eq = pair.find('=');
    std::string key, value;
    if (!percent_decode(pair.substr(0, eq), key, true) ||
        (eq != std::string_view::npos && !percent_decode(pair.substr(eq + 1), value, true))) {
      req.target_valid = false;
      continue;
    }
    req.query[key] = value;
  }
  return req;
}

}  // namespace vvt::server
