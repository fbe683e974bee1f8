// Profile files: safe user names, atomic saves through tentacle::config, checked loads.
#include "tentacle/calibration/profile_store.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "tentacle/calibration/activation_map.h"
#include "tentacle/config/text_config.h"

namespace tentacle::calibration {
namespace {

constexpr std::string_view kFilePrefix = "channel";
constexpr const char* kActiveUserFile = "active_user";
constexpr std::string_view kFileExtension = ".txtpb";

bool IsAlnum(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; }

// The channel of a file name "channel<N>.txtpb", or false when the name is not one.
bool ParseChannelFileName(const std::string& name, std::uint32_t* channel) {
  if (name.size() <= kFilePrefix.size() + kFileExtension.size()) return false;
  if (name.compare(0, kFilePrefix.size(), kFilePrefix) != 0) return false;
  if (name.compare(name.size() - kFileExtension.size(), kFileExtension.size(), kFileExtension) !=
      0) {
    return false;
  }
  const char* begin = name.data() + kFilePrefix.size();
  const char* end = name.data() + name.size() - kFileExtension.size();
  const auto [ptr, ec] = std::from_chars(begin, end, *channel);
  // Only the canonical spelling PathFor writes ("channel7", not "channel007").
  return ec == std::errc() && ptr == end && std::to_string(*channel) == std::string(begin, end);
}

}  // namespace

std::string CheckUserName(std::string_view user) {
  const std::string quoted = "user name '" + std::string(user) + "'";
  if (user.empty()) return "user name is empty";
  if (user.size() > kMaxUserNameLength) {
    return quoted + " is longer than " + std::to_string(kMaxUserNameLength) + " characters";
  }
  // A leading letter or digit excludes ".", "..", hidden directories and option-like names.
  if (!IsAlnum(user.front())) return quoted + " must start with a letter or a digit";
  for (char c : user) {
    if (!IsAlnum(c) && c != '.' && c != '_' && c != '-') {
      return quoted + " may only contain letters, digits, '.', '_' and '-'";
    }
  }
  return {};
}

ProfileStore::ProfileStore(std::filesystem::path directory) : directory_(std::move(directory)) {}

std::filesystem::path ProfileStore::PathFor(std::string_view user, std::uint32_t channel) const {
  const std::string problem = CheckUserName(user);
  if (!problem.empty()) throw std::invalid_argument(problem);
  return directory_ / std::string(user) /
         (std::string(kFilePrefix) + std::to_string(channel) + std::string(kFileExtension));
}

std::filesystem::path ProfileStore::Save(
    const tentacle::config::CalibrationProfile& profile) const {
  std::filesystem::path path = PathFor(profile.user(), profile.channel());
  // Refuse to store what could not be loaded again.
  ActivationMap::FromProfile(profile);
  tentacle::config::SaveTextFile(path.string(), profile);
  return path;
}

void ProfileStore::RememberActiveUser(std::string_view user) const {
  const std::string problem = CheckUserName(user);
  if (!problem.empty()) throw std::invalid_argument(problem);
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  const std::filesystem::path path = directory_ / kActiveUserFile;
  const std::filesystem::path temporary = path.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << user << "\n";
    if (!out) throw tentacle::config::ConfigError(temporary.string() + ": cannot be written");
  }
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw tentacle::config::ConfigError(path.string() + ": " + ec.message());
}

std::string ProfileStore::ActiveUser() const {
  std::ifstream in(directory_ / kActiveUserFile);
  std::string user;
  if (!(in >> user) || !CheckUserName(user).empty()) return {};
  return user;
}

tentacle::config::CalibrationProfile ProfileStore::Load(std::string_view user,
                                                        std::uint32_t channel) const {
  const std::filesystem::path path = PathFor(user, channel);
  tentacle::config::CalibrationProfile profile;
  tentacle::config::LoadTextFile(path.string(), profile);
  if (profile.user() != user || profile.channel() != channel) {
    throw tentacle::config::ConfigError(path.string() + ": holds the profile of user '" +
                                        profile.user() + "' channel " +
                                        std::to_string(profile.channel()) + ", expected '" +
                                        std::string(user) + "' channel " + std::to_string(channel));
  }
  try {
    ActivationMap::FromProfile(profile);
  } catch (const std::invalid_argument& error) {
    throw tentacle::config::ConfigError(path.string() + ": " + error.what());
  }
  return profile;
}

bool ProfileStore::Contains(std::string_view user, std::uint32_t channel) const {
  if (!CheckUserName(user).empty()) return false;
  std::error_code ec;
  return std::filesystem::is_regular_file(PathFor(user, channel), ec);
}

std::vector<std::uint32_t> ProfileStore::Channels(std::string_view user) const {
  std::vector<std::uint32_t> channels;
  if (!CheckUserName(user).empty()) return channels;
  std::error_code ec;
  std::filesystem::directory_iterator it(directory_ / std::string(user), ec);
  if (ec) return channels;
  for (const auto& entry : it) {
    std::uint32_t channel = 0;
    if (entry.is_regular_file(ec) &&
        ParseChannelFileName(entry.path().filename().string(), &channel)) {
      channels.push_back(channel);
    }
  }
  std::sort(channels.begin(), channels.end());
  return channels;
}

}  // namespace tentacle::calibration
