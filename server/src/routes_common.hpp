#pragma once
// Helpers shared by the route files: JSON responses, ids from paths, pagination, query checks.

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "http_message.hpp"
#include "paged.hpp"
#include "problem.hpp"
#include "router.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"

namespace vvt::server {

Response json_response(int status, const nlohmann::json& body);
// 201 Created with the new resource's JSON and its Location.
Response created_response(const nlohmann::json& body, const std::string& location);
Response no_content();

// The positive integer capture `name` of the route; 400 naming it otherwise.
std::int64_t path_id(const RouteContext& ctx, const std::string& name = "id");

// 400 naming the first query parameter not in `allowed`.
void check_query(const Request& request, std::initializer_list<const char*> allowed);
// An optional positive integer query parameter (e.g. a filter by id); 400 if malformed.
std::optional<std::int64_t> query_id(const Request& request, const std::string& name);
std::optional<double> query_number(const Request& request, const std::string& name);
// An optional query parameter that must be one of `choices`; 400 naming it and them otherwise.
std::optional<std::string> query_choice(const Request& request, const std::string& name,
                                        std::initializer_list<const char*> choices);
// An optional ISO 8601 UTC date (YYYY-MM-DD) or timestamp (YYYY-MM-DDThh:mm:ss[.fff]Z), as
// records store them (so it compares as text); 400 naming it otherwise.
std::optional<std::string> query_timestamp(const Request& request, const std::string& name);

struct Page {
  std::int64_t limit = 100;  // 1..1000
  std::int64_t offset = 0;
};
// ?limit=&offset=; 400 naming the parameter if malformed or out of range.
Page parse_page(const Request& request);
// {"items": [...], "total": n, "limit": l, "offset": o, "next": "<path>?...": or null}
nlohmann::json page_json(nlohmann::json items, std::int64_t total, const Page& page,
                         const Request& request);

Problem not_found_problem(const char* what, std::int64_t id);
// The record, or a 404 Problem "<what> <id> does not exist".
template <class T>
T found(std::optional<T> record, const char* what, std::int64_t id) {
  if (!record) throw not_found_problem(what, id);
  return std::move(*record);
}
// A 422 Problem "<what> <id> does not exist" naming the field that referred to it.
Problem missing_reference(const char* what, std::int64_t id, const std::string& field);

// page_json of a repository's page, each record mapped by to_json.
template <class T, class ToJson>
nlohmann::json paged_json(const Paged<T>& records, ToJson&& to_json, const Page& page,
                          const Request& request) {
  nlohmann::json items = nlohmann::json::array();
  for (const auto& r : records.items) items.push_back(to_json(r));
  return page_json(std::move(items), records.total, page, request);
}

// Runs fn and returns its result; core's refusals of one input (a JsonError, which names the
// member, or an InvalidArgument or NumericalError, prefixed with the field) become a 422 naming
// the field.
template <class F>
auto validated(const std::string& field, F&& fn) {
  try {
    return fn();
  } catch (const api::JsonError& e) {
    throw unprocessable(e.what(), field);
  } catch (const vvt::InvalidArgument& e) {
    throw unprocessable(field + ": " + e.what(), field);
  } catch (const vvt::NumericalError& e) {
    throw unprocessable(field + ": " + e.what(), field);
  }
}

// Parses stored JSON text (the store only holds JSON it wrote itself).
nlohmann::json stored_json(const std::string& text);
nlohmann::json optional_json(const std::optional<std::string>& text);
nlohmann::json optional_number_json(const std::optional<double>& v);
nlohmann::json optional_id_json(const std::optional<std::int64_t>& v);

}  // namespace vvt::server
