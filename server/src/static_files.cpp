#include "static_files.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace vvt::server {

namespace fs = std::filesystem;

StaticFiles::StaticFiles(std::string root) {
  if (root.empty()) return;
  std::error_code ec;
  const auto canonical = fs::canonical(root, ec);
  if (!ec && fs::is_directory(canonical, ec)) root_ = canonical.string();
}

std::string content_type_for(const std::string& filename) {
  const std::string ext = fs::path(filename).extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".woff2") return "font/woff2";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  if (ext == ".yaml" || ext == ".yml") return "application/yaml";
  return "application/octet-stream";
}

std::optional<Response> StaticFiles::serve(const std::string& path) const {
  if (root_.empty() || path.empty() || path.front() != '/') return std::nullopt;
  if (path.find('\\') != std::string::npos || path.find('\0') != std::string::npos) {
    return std::nullopt;
  }
  // Reject any "." or ".." segment outright rather than normalising it away.
  std::string relative = path.substr(1);
  std::stringstream segments(relative);
  std::string segment;
  while (std::getline(segments, segment, '/')) {
    if (segment == ".." || segment == ".") return std::nullopt;
  }
  if (relative.empty() || relative.back() == '/') relative += "index.html";
  std::error_code ec;
  const fs::path candidate = fs::weakly_canonical(fs::path(root_) / relative, ec);
  if (ec) return std::nullopt;
  const std::string resolved = candidate.string();
  // Symlinks may point anywhere: the resolved path must stay under the root.
  if (resolved.compare(0, root_.size(), root_) != 0 ||
      (resolved.size() > root_.size() && resolved[root_.size()] != '/')) {
    return std::nullopt;
  }
  if (!fs::is_regular_file(candidate, ec)) return std::nullopt;
  std::ifstream in(candidate, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream body;
  body << in.rdbuf();
  Response r;
  r.status = 200;
  r.content_type = content_type_for(resolved);
  r.body = body.str();
  return r;
}

}  // namespace vvt::server
