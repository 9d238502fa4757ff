#pragma once
// Strict reading of JSON request bodies: the wrong media type is 415, malformed JSON 400, and every
// field is checked for type; unknown fields are rejected (a typo must not be silently ignored).
// Errors are Problems naming the field by its path, e.g. "params.order".

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "http_message.hpp"

namespace vvt::server {

// Requires Content-Type application/json (415 otherwise) and a JSON object body (400 otherwise).
nlohmann::json parse_json_object_body(const Request& request);

// Reads the members of one JSON object; call done() at the end to reject unknown members.
class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& object, std::string path);

  bool has(const std::string& key) const;
  std::string required_string(const std::string& key, size_t max_length = 200);
  std::optional<std::string> optional_string(const std::string& key, size_t max_length = 200);
  double required_number(const std::string& key);
  std::optional<double> optional_number(const std::string& key);
  std::int64_t required_integer(const std::string& key);
  std::optional<std::int64_t> optional_integer(const std::string& key);
  std::optional<bool> optional_bool(const std::string& key);
  // A positive integer id.
  std::int64_t required_id(const std::string& key);
  std::optional<std::int64_t> optional_id(const std::string& key);
  std::vector<double> required_number_array(const std::string& key);
  // The raw member (for nested objects): checks it is an object.
  const nlohmann::json& required_object(const std::string& key);
  const nlohmann::json* optional_object(const std::string& key);
  // Any JSON value, not type-checked here (the caller validates it).
  const nlohmann::json* optional_value(const std::string& key);

  std::string field(const std::string& key) const;  // "path.key"
  void done() const;                                // 400 naming the first unknown member

 private:
  const nlohmann::json* get(const std::string& key, bool required);
  const nlohmann::json& object_;
  std::string path_;
  std::set<std::string> seen_;
};

}  // namespace vvt::server
