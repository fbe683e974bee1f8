// Per-user calibration profiles on disk: <directory>/<user>/channel<N>.txtpb, Protobuf text.
//
// User names become directory names, so they are restricted to a safe alphabet: a name can
// never climb out of the store (no "..", no separators, no leading dot or dash). Files are
// written atomically by tentacle::config and checked on load, so a profile that is loaded is
// always one that ActivationMap::FromProfile accepts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "tentacle/config/calibration.pb.h"

namespace tentacle::calibration {

/// Longest user name, characters (the CalibrationRequest topic carries string<63>).
inline constexpr std::size_t kMaxUserNameLength = 63;

/// Why `user` cannot name a profile directory, or an empty string if it can. Allowed: 1 to 63
/// characters from [A-Za-z0-9._-], starting with a letter or a digit.
std::string CheckUserName(std::string_view user);

class ProfileStore {
 public:
  /// A store rooted at `directory` (created on the first Save).
  explicit ProfileStore(std::filesystem::path directory);

  /// The file of `user`'s profile for EMG `channel` (0-based). Throws std::invalid_argument for
  /// a bad user name.
  std::filesystem::path PathFor(std::string_view user, std::uint32_t channel) const;

  /// Writes `profile` to PathFor(profile.user(), profile.channel()) and returns that path.
  /// Throws std::invalid_argument for a bad user name or an unusable profile (the reason of
  /// ActivationMap::FromProfile), tentacle::config::ConfigError when the file cannot be written.
  std::filesystem::path Save(const tentacle::config::CalibrationProfile& profile) const;

  /// Reads `user`'s profile for `channel`. Throws std::invalid_argument for a bad user name and
  /// tentacle::config::ConfigError (naming the file) when it is missing, malformed, belongs to
  /// another user or channel, or is unusable.
  tentacle::config::CalibrationProfile Load(std::string_view user, std::uint32_t channel) const;

  /// Whether a profile file exists for `user` and `channel` (false for a bad user name).
  bool Contains(std::string_view user, std::uint32_t channel) const;

  /// Channels with a stored profile for `user`, ascending (empty for a bad or unknown user).
  std::vector<std::uint32_t> Channels(std::string_view user) const;

  /// Records `user` as the one whose profiles are in use (the file `active_user` in the
  /// directory, written atomically), so that a restarted control picks them up again. Throws
  /// std::invalid_argument for a bad user name, config::ConfigError when it cannot be written.
  void RememberActiveUser(std::string_view user) const;
  /// The user RememberActiveUser() recorded last; empty when none was, or the file does not
  /// hold a valid user name.
  std::string ActiveUser() const;

  const std::filesystem::path& directory() const noexcept { return directory_; }

 private:
  std::filesystem::path directory_;
};

}  // namespace tentacle::calibration
