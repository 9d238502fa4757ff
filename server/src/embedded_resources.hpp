#pragma once
// Files compiled into the binary at build time (see server/CMakeLists.txt): api/openapi.yaml.
// (The migrations are in migrations.hpp.)

#include <string_view>

namespace vvt::server {

std::string_view embedded_openapi_yaml();

}  // namespace vvt::server
