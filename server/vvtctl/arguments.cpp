#include "arguments.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

namespace vvtctl {

ParsedArguments::ParsedArguments(Args args, const std::set<std::string>& value_options,
                                 const std::set<std::string>& flag_options) {
  for (size_t i = 0; i < args.size(); ++i) {
    std::string arg(args[i]);
    if (arg.rfind("--", 0) != 0 || arg == "--") {
      positional_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2);
    std::optional<std::string> inline_value;
    if (auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    if (value_options.count(name)) {
      if (inline_value) {
        values_[name] = *inline_value;
      } else if (i + 1 < args.size()) {
        values_[name] = std::string(args[++i]);
      } else {
        throw UsageError("option --" + name + " needs a value");
      }
    } else if (flag_options.count(name)) {
      if (inline_value) throw UsageError("option --" + name + " takes no value");
      flags_.insert(name);
    } else {
      throw UsageError("unknown option --" + name);
    }
  }
}

std::optional<std::string> ParsedArguments::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

double parse_number(std::string_view text, const std::string& what) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v)) {
    throw UsageError(what + ": '" + std::string(text) + "' is not a finite number");
  }
  return v;
}

std::optional<double> ParsedArguments::number(const std::string& name) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  return parse_number(*v, "--" + name);
}

std::optional<int> ParsedArguments::integer(const std::string& name) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  int out = 0;
  auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (ec != std::errc() || ptr != v->data() + v->size()) {
    throw UsageError("--" + name + ": '" + *v + "' is not an integer");
  }
  return out;
}

std::optional<std::vector<double>> ParsedArguments::numbers(const std::string& name) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  std::vector<double> out;
  std::stringstream ss(*v);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(parse_number(item, "--" + name));
  if (out.empty()) throw UsageError("--" + name + ": empty list");
  return out;
}

}  // namespace vvtctl
