// The routes that parse large bodies, serialise many samples or run numerics are offloaded (the
// listener runs them on its compute pool, off the I/O threads); the quick ones are not.

#include <gtest/gtest.h>

#include "server_test_support.hpp"

namespace vvt::server::testing {
namespace {

TEST_F(ServerTest, HeavyRoutesRunOffTheIoThreads) {
  const auto request = [](const std::string& method, const std::string& target) {
    return make_request(method, target, "", {});
  };
  for (const auto& [method, target] : std::vector<std::pair<std::string, std::string>>{
           {"POST", "/api/v1/experiments"},
           {"GET", "/api/v1/experiments/3/samples"},
           {"GET", "/api/v1/experiments/3/samples.csv"},
           {"POST", "/api/v1/models"},
           {"POST", "/api/v1/controllers"},
           {"GET", "/api/v1/families/2/bode"}}) {
    EXPECT_TRUE(app_->offloaded(request(method, target))) << method << " " << target;
  }
  for (const auto& [method, target] :
       std::vector<std::pair<std::string, std::string>>{{"GET", "/api/v1/models/1"},
                                                        {"GET", "/api/v1/health"},
                                                        {"POST", "/api/v1/jobs"},
                                                        {"GET", "/api/v1/nowhere"},
                                                        {"GET", "/index.html"}}) {
    EXPECT_FALSE(app_->offloaded(request(method, target))) << method << " " << target;
  }
}

}  // namespace
}  // namespace vvt::server::testing
