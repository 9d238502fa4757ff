#pragma once
// Files and facts compiled into the binary at build time (see server/CMakeLists.txt):
// api/openapi.yaml and the project version. (The migrations are in migrations.hpp.)

#include <string_view>

namespace vvt::server {

std::string_view embedded_openapi_yaml();
std::string_view server_version();

}  // namespace vvt::server
