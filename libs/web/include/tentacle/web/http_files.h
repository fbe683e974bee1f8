// The plain-HTTP half of tentacle-web: GET (or HEAD) of a file under the assets folder, as a
// reply the server hands to websocketpp. Pure (the file system only): the path is
// percent-decoded, a segment "..", a backslash or a NUL is refused before the file system is
// asked, "/" and folders mean their index.html, the Content-Type comes from the extension, and
// anything else is a 404 (or 405 for another method). Files are served as they are, never
// listed.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tentacle::web {

struct HttpReply {
  int status = 404;
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
};

/// A file larger than this is not served (the dashboard's files are < 1 MiB).
inline constexpr std::size_t kMaxServedFileBytes = 32u << 20;

/// The reply to `method` `resource` (the request target: path, maybe "?query") from
/// `assets_dir` ("" serves nothing).
HttpReply ServeFile(const std::string& assets_dir, std::string_view method,
                    std::string_view resource);

/// The Content-Type of a file name by its extension ("application/octet-stream" when unknown).
std::string_view ContentTypeOf(std::string_view file_name);

}  // namespace tentacle::web
