#pragma once
// What the fuzz targets share: a property check that fails loudly (abort, so that libFuzzer and
// the standalone driver both keep the input) whatever the build type, and the input as text.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace vvt::fuzz {

[[noreturn]] inline void fail(const char* what, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: fuzz property violated: %s\n", file, line, what);
  std::abort();
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace vvt::fuzz

#define VVT_FUZZ_CHECK(condition) \
  ((condition) ? static_cast<void>(0) : ::vvt::fuzz::fail(#condition, __FILE__, __LINE__))
