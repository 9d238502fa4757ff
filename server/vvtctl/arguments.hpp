#pragma once
// A small, strict parser for "--name value" and "--flag" options plus positional arguments.
// Unknown options are errors: a typo must never be silently ignored by a script.

#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"

namespace vvtctl {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ParsedArguments {
 public:
  // value_options take a value ("--kp 0.1" or "--kp=0.1"); flag_options take none.
  ParsedArguments(Args args, const std::set<std::string>& value_options,
                  const std::set<std::string>& flag_options);

  bool has(const std::string& name) const {
    return values_.count(name) > 0 || flags_.count(name) > 0;
  }
  std::optional<std::string> value(const std::string& name) const;
  // Parses a finite double; UsageError naming the option otherwise.
  std::optional<double> number(const std::string& name) const;
  std::optional<int> integer(const std::string& name) const;
  // Comma-separated finite doubles, e.g. "--r 1,20".
  std::optional<std::vector<double>> numbers(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
  std::vector<std::string> positional_;
};

// Parses a finite double from text; throws UsageError("<what>: ...") otherwise.
double parse_number(std::string_view text, const std::string& what);

}  // namespace vvtctl
