#pragma once
// Enum <-> name tables: to_string and the parser read one list, so they cannot drift apart.
//   constexpr std::pair<Colour, std::string_view> kNames[] = {{Colour::red, "red"}, ...};

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

#include "vvt/error.hpp"

namespace vvt {

// The name of `value` (the first entry's for a value not in the table).
template <typename E, std::size_t N>
std::string_view name_of(const std::pair<E, std::string_view> (&names)[N], E value) {
  for (const auto& [v, name] : names) {
    if (v == value) return name;
  }
  return names[0].second;
}

// The value named `name`; InvalidArgument "unknown <what> 'x' (expected a, b or c)" otherwise.
template <typename E, std::size_t N>
E value_named(const std::pair<E, std::string_view> (&names)[N], std::string_view name,
              const char* what) {
  std::string valid;
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i].second == name) return names[i].first;
    valid += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(names[i].second);
  }
  throw InvalidArgument(std::string("unknown ") + what + " '" + std::string(name) + "' (expected " +
                        valid + ")");
}

}  // namespace vvt
