#pragma once
// Where the tests find the source tree, the test data and the binaries they run. The build passes
// these as paths relative to the folder of the test binary (VVT_*_REL), not as absolute paths, so
// that the compiled tests are the same in every clone and the compiler cache serves a clone in
// another folder; they are resolved here against /proc/self/exe at run time.

#include <unistd.h>

#include <stdexcept>
#include <string>

namespace vvt::testing {

inline std::string test_binary_dir() {
  static const std::string dir = [] {
    char buffer[4096];
    const ssize_t n = readlink("/proc/self/exe", buffer, sizeof buffer - 1);
    if (n <= 0) throw std::runtime_error("cannot read /proc/self/exe");
    const std::string path(buffer, static_cast<size_t>(n));
    return path.substr(0, path.rfind('/'));
  }();
  return dir;
}

inline std::string from_test_binary_dir(const char* relative) {
  return test_binary_dir() + "/" + relative;
}

}  // namespace vvt::testing

#define VVT_SOURCE_DIR ::vvt::testing::from_test_binary_dir(VVT_SOURCE_DIR_REL)
#define VVT_BINARY_DIR ::vvt::testing::from_test_binary_dir(VVT_BINARY_DIR_REL)
#define VVT_TEST_DATA_DIR ::vvt::testing::from_test_binary_dir(VVT_TEST_DATA_DIR_REL)
#define VVT_REFERENCE_DIR ::vvt::testing::from_test_binary_dir(VVT_REFERENCE_DIR_REL)
#ifdef VVTCTL_PATH_REL
#define VVTCTL_PATH ::vvt::testing::from_test_binary_dir(VVTCTL_PATH_REL)
#endif
#ifdef VVT_BENCH_PEER_PATH_REL
#define VVT_BENCH_PEER_PATH ::vvt::testing::from_test_binary_dir(VVT_BENCH_PEER_PATH_REL)
#endif
#ifdef VVT_AGENT_PATH_REL
#define VVT_AGENT_PATH ::vvt::testing::from_test_binary_dir(VVT_AGENT_PATH_REL)
#endif
#ifdef VVT_SERVER_PATH_REL
#define VVT_SERVER_PATH ::vvt::testing::from_test_binary_dir(VVT_SERVER_PATH_REL)
#endif
