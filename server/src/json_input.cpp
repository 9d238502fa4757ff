#include "json_input.hpp"

#include <cmath>

#include "problem.hpp"

namespace vvt::server {

using nlohmann::json;

json parse_json_object_body(const Request& request) {
  const std::string media = request.media_type();
  if (media != "application/json") {
    throw unsupported_media_type(
        "expected Content-Type application/json, got '" + request.header("content-type") + "'",
        "application/json");
  }
  json body = json::parse(request.body, nullptr, false);
  if (body.is_discarded()) {
    // Locate the syntax error for the message (the exception carries the byte offset).
    try {
      const json again = json::parse(request.body);
      (void)again;
    } catch (const json::parse_error& e) {
      throw bad_request("malformed JSON: " + std::string(e.what()), "body");
    } catch (const json::out_of_range& e) {
      // Valid syntax but a number no double holds (1e999): bad input, never infinity.
      throw bad_request("number out of range: " + std::string(e.what()), "body");
    }
    throw bad_request("malformed JSON", "body");
  }
  if (!body.is_object()) throw bad_request("the body must be a JSON object", "body");
  return body;
}

ObjectReader::ObjectReader(const json& object, std::string path)
    : object_(object), path_(std::move(path)) {
  if (!object_.is_object()) throw bad_request(path_ + " must be a JSON object", path_);
}

std::string ObjectReader::field(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool ObjectReader::has(const std::string& key) const {
  return object_.contains(key);
}

const json* ObjectReader::get(const std::string& key, bool required) {
  seen_.insert(key);
  auto it = object_.find(key);
  if (it == object_.end() || it->is_null()) {
    if (required) throw bad_request("missing required field " + field(key), field(key));
    return nullptr;
  }
  return &*it;
}

std::optional<std::string> ObjectReader::optional_string(const std::string& key,
                                                         size_t max_length) {
  const json* v = get(key, false);
  if (!v) return std::nullopt;
  if (!v->is_string()) throw bad_request(field(key) + " must be a string", field(key));
  auto s = v->get<std::string>();
  if (s.size() > max_length) {
    throw unprocessable(field(key) + " is longer than " + std::to_string(max_length) + " bytes",
                        field(key));
  }
  return s;
}

std::string ObjectReader::required_string(const std::string& key, size_t max_length) {
  get(key, true);
  return *optional_string(key, max_length);
}

std::optional<double> ObjectReader::optional_number(const std::string& key) {
  const json* v = get(key, false);
  if (!v) return std::nullopt;
  if (!v->is_number()) throw bad_request(field(key) + " must be a number", field(key));
  const double d = v->get<double>();
  if (!std::isfinite(d)) throw unprocessable(field(key) + " must be finite", field(key));
  return d;
}

double ObjectReader::required_number(const std::string& key) {
  get(key, true);
  return *optional_number(key);
}

std::optional<std::int64_t> ObjectReader::optional_integer(const std::string& key) {
  const json* v = get(key, false);
  if (!v) return std::nullopt;
  if (!v->is_number_integer()) throw bad_request(field(key) + " must be an integer", field(key));
  if (v->is_number_unsigned() && v->get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
    throw unprocessable(field(key) + " is out of range", field(key));
  }
  return v->get<std::int64_t>();
}

std::int64_t ObjectReader::required_integer(const std::string& key) {
  get(key, true);
  return *optional_integer(key);
}

std::optional<bool> ObjectReader::optional_bool(const std::string& key) {
  const json* v = get(key, false);
  if (!v) return std::nullopt;
  if (!v->is_boolean()) throw bad_request(field(key) + " must be true or false", field(key));
  return v->get<bool>();
}

std::optional<std::int64_t> ObjectReader::optional_id(const std::string& key) {
  auto v = optional_integer(key);
  if (v && *v <= 0) throw bad_request(field(key) + " must be a positive integer id", field(key));
  return v;
}

std::int64_t ObjectReader::required_id(const std::string& key) {
  get(key, true);
  return *optional_id(key);
}

std::vector<double> ObjectReader::required_number_array(const std::string& key) {
  const json* v = get(key, true);
  if (!v->is_array()) throw bad_request(field(key) + " must be an array of numbers", field(key));
  std::vector<double> out;
  for (size_t i = 0; i < v->size(); ++i) {
    const auto& e = (*v)[i];
    const std::string f = field(key) + "[" + std::to_string(i) + "]";
    if (!e.is_number()) throw bad_request(f + " must be a number", f);
    out.push_back(e.get<double>());
  }
  return out;
}

const json& ObjectReader::required_object(const std::string& key) {
  const json* v = get(key, true);
  if (!v->is_object()) throw bad_request(field(key) + " must be a JSON object", field(key));
  return *v;
}

const json* ObjectReader::optional_object(const std::string& key) {
  const json* v = get(key, false);
  if (v && !v->is_object()) throw bad_request(field(key) + " must be a JSON object", field(key));
  return v;
}

const json* ObjectReader::optional_value(const std::string& key) {
  return get(key, false);
}

void ObjectReader::done() const {
  for (auto it = object_.begin(); it != object_.end(); ++it) {
    if (!seen_.count(it.key())) {
      throw bad_request("unknown field " + field(it.key()), field(it.key()));
    }
  }
}

}  // namespace vvt::server
