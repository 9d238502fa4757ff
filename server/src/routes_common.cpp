#include "routes_common.hpp"

#include <charconv>
#include <cmath>

#include "problem.hpp"

namespace vvt::server {

using nlohmann::json;

Response json_response(int status, const json& body) {
  Response r;
  r.status = status;
  r.content_type = "application/json";
  r.body = body.dump(-1, ' ', false, json::error_handler_t::replace);
  return r;
}

Response created_response(const json& body, const std::string& location) {
  Response r = json_response(201, body);
  r.headers.emplace_back("Location", location);
  return r;
}

Response no_content() {
  Response r;
  r.status = 204;
  r.content_type.clear();
  return r;
}

namespace {

std::optional<std::int64_t> parse_positive(const std::string& text) {
  std::int64_t v = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || v <= 0) return std::nullopt;
  return v;
}

}  // namespace

std::int64_t path_id(const RouteContext& ctx, const std::string& name) {
  auto it = ctx.params.find(name);
  const std::string text = it == ctx.params.end() ? "" : it->second;
  auto v = parse_positive(text);
  if (!v) throw bad_request("'" + text + "' is not a valid id (a positive integer)", name);
  return *v;
}

void check_query(const Request& request, std::initializer_list<const char*> allowed) {
  for (const auto& [key, value] : request.query) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) throw bad_request("unknown query parameter '" + key + "'", key);
  }
}

std::optional<std::int64_t> query_id(const Request& request, const std::string& name) {
  auto it = request.query.find(name);
  if (it == request.query.end()) return std::nullopt;
  auto v = parse_positive(it->second);
  if (!v) throw bad_request(name + " must be a positive integer id", name);
  return v;
}

std::optional<double> query_number(const Request& request, const std::string& name) {
  auto it = request.query.find(name);
  if (it == request.query.end()) return std::nullopt;
  double v = 0.0;
  const std::string& t = it->second;
  auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || ptr != t.data() + t.size() || !std::isfinite(v)) {
    throw bad_request(name + " must be a finite number", name);
  }
  return v;
}

std::optional<std::string> query_choice(const Request& request, const std::string& name,
                                        std::initializer_list<const char*> choices) {
  auto it = request.query.find(name);
  if (it == request.query.end()) return std::nullopt;
  std::string listed;
  for (const char* c : choices) {
    if (it->second == c) return it->second;
    listed += listed.empty() ? "" : ", ";
    listed += c;
  }
  throw bad_request(name + " must be one of " + listed, name);
}

std::optional<std::string> query_timestamp(const Request& request, const std::string& name) {
  auto it = request.query.find(name);
  if (it == request.query.end()) return std::nullopt;
  const std::string& t = it->second;
  // Digit positions of YYYY-MM-DD and of the time that may follow.
  const auto digits = [&](std::size_t from, std::size_t n) {
    if (t.size() < from + n) return false;
    for (std::size_t i = from; i < from + n; ++i) {
      if (t[i] < '0' || t[i] > '9') return false;
    }
    return true;
  };
  bool ok =
      digits(0, 4) && t.size() >= 10 && t[4] == '-' && digits(5, 2) && t[7] == '-' && digits(8, 2);
  if (ok && t.size() > 10) {
    ok = t.size() >= 20 && t[10] == 'T' && digits(11, 2) && t[13] == ':' && digits(14, 2) &&
         t[16] == ':' && digits(17, 2) && t.back() == 'Z' &&
         (t.size() == 20 || (t[19] == '.' && t.size() > 21 && digits(20, t.size() - 21)));
  }
  if (!ok) {
    throw bad_request(name + " must be an ISO 8601 UTC date or time, e.g. 2026-12-25 or " +
                          "2026-12-25T08:30:00Z",
                      name);
  }
  return t;
}

Page parse_page(const Request& request) {
  Page page;
  auto read = [&](const char* name, std::int64_t lo, std::int64_t hi, std::int64_t& out) {
    auto it = request.query.find(name);
    if (it == request.query.end()) return;
    std::int64_t v = 0;
    const std::string& t = it->second;
    auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || ptr != t.data() + t.size() || v < lo || v > hi) {
      throw bad_request(std::string(name) + " must be an integer in [" + std::to_string(lo) + ", " +
                            std::to_string(hi) + "]",
                        name);
    }
    out = v;
  };
  read("limit", 1, 1000, page.limit);
  read("offset", 0, INT64_MAX / 2, page.offset);
  return page;
}

json page_json(json items, std::int64_t total, const Page& page, const Request& request) {
  json next = nullptr;
  if (page.offset + page.limit < total) {
    std::string query;
    for (const auto& [key, value] : request.query) {
      if (key == "limit" || key == "offset") continue;
      query += key + "=" + value + "&";  // filters are ids and words: no escaping needed
    }
    next = request.path + "?" + query + "limit=" + std::to_string(page.limit) +
           "&offset=" + std::to_string(page.offset + page.limit);
  }
  return {{"items", std::move(items)},
          {"total", total},
          {"limit", page.limit},
          {"offset", page.offset},
          {"next", next}};
}

Problem not_found_problem(const char* what, std::int64_t id) {
  return not_found(std::string(what) + " " + std::to_string(id) + " does not exist");
}

Problem missing_reference(const char* what, std::int64_t id, const std::string& field) {
  return unprocessable(std::string(what) + " " + std::to_string(id) + " does not exist", field);
}

json stored_json(const std::string& text) {
  return json::parse(text);
}
json optional_json(const std::optional<std::string>& text) {
  return text ? json::parse(*text) : json(nullptr);
}
json optional_number_json(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}
json optional_id_json(const std::optional<std::int64_t>& v) {
  return v ? json(*v) : json(nullptr);
}

}  // namespace vvt::server
