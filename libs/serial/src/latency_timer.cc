#include "tentacle/serial/latency_timer.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace tentacle::serial {
namespace {

bool ReadInt(const std::string& path, int* value) {
  std::ifstream in(path);
  return static_cast<bool>(in >> *value);
}

}  // namespace

LatencyTimer LowerLatencyTimer(const std::string& device, int target_ms,
                               const std::string& sysfs_root) {
  namespace fs = std::filesystem;
  LatencyTimer timer;
  std::error_code error;
  const fs::path resolved = fs::canonical(device, error);
  if (error) return timer;  // nothing to resolve: opening the port reports the problem
  const std::string attribute =
      sysfs_root + "/bus/usb-serial/devices/" + resolved.filename().string() + "/latency_timer";
  int value = -1;
  if (!fs::exists(attribute, error) || !ReadInt(attribute, &value)) return timer;
  timer.present = true;
  timer.attribute = attribute;
  timer.before_ms = value;
  timer.after_ms = value;
  if (value <= target_ms) return timer;
  {
    std::ofstream out(attribute);
    if (out) out << target_ms << '\n';
    out.flush();
    if (!out) {
      timer.problem = attribute + " is " + std::to_string(value) + " ms and cannot be written (" +
                      std::strerror(errno != 0 ? errno : EACCES) + "): run `echo " +
                      std::to_string(target_ms) + " | sudo tee " + attribute +
                      "` or install deploy/udev/99-tentacle-usb-serial.rules";
      return timer;
    }
  }
  if (ReadInt(attribute, &value)) timer.after_ms = value;
  if (timer.after_ms > target_ms) {
    timer.problem = attribute + " still reads " + std::to_string(timer.after_ms) +
                    " ms after writing " + std::to_string(target_ms);
  }
  return timer;
}

}  // namespace tentacle::serial
