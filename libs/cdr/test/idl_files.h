// The repo's idl/*.idl as the tests and the fuzzer use them: read from the source tree, with the
// `#include "header.idl"` resolved the way the recorder's schemas have it (header.idl inlined).
#pragma once

#include <string>
#include <vector>

namespace tentacle::cdr::testing {

/// The files of idl/ that define topic types (all but header.idl), without the extension.
const std::vector<std::string>& TopicIdlFiles();
/// idl/`name`.idl as it is.
std::string ReadIdl(const std::string& name);
/// idl/`name`.idl with header.idl inlined in place of its #include line.
std::string ResolvedIdl(const std::string& name);

}  // namespace tentacle::cdr::testing
