#pragma once
// Static files of the dashboard (web/) at "/". Paths are resolved inside the web root only: ".."
// segments, absolute paths, backslashes and symlinks that leave the root are refused (404).

#include <optional>
#include <string>

#include "http_message.hpp"

namespace vvt::server {

class StaticFiles {
 public:
  explicit StaticFiles(std::string root);  // empty root: no static files
  // The file for a decoded request path ("/" -> index.html), or nullopt if there is none.
  std::optional<Response> serve(const std::string& path) const;

 private:
  std::string root_;  // canonical, empty if absent
};

std::string content_type_for(const std::string& filename);

}  // namespace vvt::server
