// Pseudo-terminal pair for simulators.
#include "tentacle/serial/pty.h"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "tentacle/serial/serial_port.h"

namespace tentacle::serial {

Pty::Pty(const std::string& link) {
  master_ = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (master_ < 0) throw SerialError(std::string("posix_openpt: ") + std::strerror(errno));
  if (grantpt(master_) != 0 || unlockpt(master_) != 0) {
    ::close(master_);
    throw SerialError(std::string("grantpt/unlockpt: ") + std::strerror(errno));
  }
  char name[128];
  if (ptsname_r(master_, name, sizeof(name)) != 0) {
    ::close(master_);
    throw SerialError("ptsname failed");
  }
  slave_path_ = name;
  // Raw mode on the slave side (line discipline lives there) so bytes pass untouched.
  slave_keepalive_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave_keepalive_ < 0) {
    ::close(master_);
    throw SerialError("cannot open " + slave_path_);
  }
  ConfigureRaw(slave_keepalive_, 1'000'000, slave_path_);
  if (!link.empty()) {
    std::error_code ec;
    const std::filesystem::path path(link);
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
    std::filesystem::remove(path, ec);
    std::filesystem::create_symlink(slave_path_, path, ec);
    if (ec) {
      ::close(slave_keepalive_);
      ::close(master_);
      throw SerialError("cannot create link " + link + " -> " + slave_path_ + ": " + ec.message());
    }
    link_ = link;
  }
}

Pty::~Pty() {
  if (!link_.empty()) {
    std::error_code ec;
    // Only remove the link if it is still ours.
    if (std::filesystem::is_symlink(link_, ec) &&
        std::filesystem::read_symlink(link_, ec).string() == slave_path_) {
      std::filesystem::remove(link_, ec);
    }
  }
  if (slave_keepalive_ >= 0) ::close(slave_keepalive_);
  if (master_ >= 0) ::close(master_);
}

}  // namespace tentacle::serial
