// ServeFile (http_files.h): the request target is checked as text first, so that no crafted
// path reaches the file system outside the assets folder; symbolic links the operator placed
// inside it are followed.
#include "tentacle/web/http_files.h"

#include <filesystem>
#include <fstream>
#include <optional>

namespace tentacle::web {

namespace {

namespace fs = std::filesystem;

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// The decoded path, or nullopt when it is malformed or may leave the folder.
std::optional<std::string> SafeRelativePath(std::string_view resource) {
  resource = resource.substr(0, resource.find_first_of("?#"));
  if (resource.empty() || resource.front() != '/') return std::nullopt;
  std::string path;
  for (std::size_t i = 0; i < resource.size(); ++i) {
    if (resource[i] != '%') {
      path += resource[i];
      continue;
    }
    if (i + 2 >= resource.size()) return std::nullopt;
    const int high = HexValue(resource[i + 1]), low = HexValue(resource[i + 2]);
    if (high < 0 || low < 0) return std::nullopt;
    path += static_cast<char>(high * 16 + low);
    i += 2;
  }
  if (path.find('\0') != std::string::npos || path.find('\\') != std::string::npos) {
    return std::nullopt;
  }
  std::string relative;
  std::size_t start = 1;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    const std::string_view segment(path.data() + start, end - start);
    if (segment == "..") return std::nullopt;
    if (!segment.empty() && segment != ".") {
      if (!relative.empty()) relative += '/';
      relative += segment;
    }
    start = end + 1;
  }
  return relative;
}

HttpReply Plain(int status, std::string text) {
  HttpReply reply;
  reply.status = status;
  reply.headers = {{"Content-Type", "text/plain; charset=utf-8"}};
  reply.body = std::move(text);
  return reply;
}

}  // namespace

std::string_view ContentTypeOf(std::string_view file_name) {
  struct Type {
    std::string_view extension, type;
  };
  static constexpr Type kTypes[] = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".wasm", "application/wasm"},
      {".woff2", "font/woff2"},
  };
  for (const auto& t : kTypes) {
    if (file_name.size() >= t.extension.size() &&
        file_name.substr(file_name.size() - t.extension.size()) == t.extension) {
      return t.type;
    }
  }
  return "application/octet-stream";
}

HttpReply ServeFile(const std::string& assets_dir, std::string_view method,
                    std::string_view resource) {
  if (method != "GET" && method != "HEAD") {
    HttpReply reply = Plain(405, "only GET and HEAD: tentacle-web is read-only\n");
    reply.headers.emplace_back("Allow", "GET, HEAD");
    return reply;
  }
  const auto relative = SafeRelativePath(resource);
  if (!relative) return Plain(404, "not found\n");
  if (assets_dir.empty()) return Plain(404, "not found (no --assets folder)\n");
  fs::path file = fs::path(assets_dir) / *relative;
  std::error_code ec;
  if (fs::is_directory(file, ec)) file /= "index.html";
  if (!fs::is_regular_file(file, ec)) return Plain(404, "not found\n");
  const auto size = fs::file_size(file, ec);
  if (ec || size > kMaxServedFileBytes) return Plain(404, "not found\n");
  std::ifstream in(file, std::ios::binary);
  std::string body(static_cast<std::size_t>(size), '\0');
  if (!in.read(body.data(), static_cast<std::streamsize>(size))) return Plain(404, "not found\n");
  HttpReply reply;
  reply.status = 200;
  reply.headers = {{"Content-Type", std::string(ContentTypeOf(file.filename().string()))},
                   {"Cache-Control", "no-cache"},
                   {"X-Content-Type-Options", "nosniff"}};
  if (method == "GET") reply.body = std::move(body);
  return reply;
}

}  // namespace tentacle::web
