// A pseudo-terminal for simulated devices: the simulator keeps the master side and offers the
// slave's path (optionally through a symlink such as /tmp/tentacle/dxl), so the real driver opens
// it exactly as it would open /dev/ttyUSB0.
#pragma once

#include <string>

namespace tentacle::serial {

class Pty {
 public:
  /// Opens a new pty pair in raw mode; `link`, when not empty, is (re)created as a symlink to the
  /// slave device and removed again on destruction.
  explicit Pty(const std::string& link = "");
  ~Pty();
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  int master_fd() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }
  const std::string& link() const { return link_; }
  /// The path a driver should open: the link if any, else the slave device.
  const std::string& device_path() const { return link_.empty() ? slave_path_ : link_; }

 private:
  int master_ = -1;
  int slave_keepalive_ = -1;  // keeps the slave open so the master never sees a hang-up
  std::string slave_path_;
  std::string link_;
};

}  // namespace tentacle::serial
