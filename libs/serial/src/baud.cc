// Baud rates through termios2 (BOTHER), so 2, 3, 4 and 4.5 Mbit/s work on adapters that support
// them. Kept apart from <termios.h>: the kernel's <asm/termbits.h> redefines its structures.
#include <asm/ioctls.h>
#include <asm/termbits.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace tentacle::serial::detail {

// Returns 0 or errno.
int SetBaudTermios2(int fd, int baud) {
  struct termios2 tio {};
  if (ioctl(fd, TCGETS2, &tio) != 0) return errno;
  tio.c_cflag &= ~static_cast<tcflag_t>(CBAUD);
  tio.c_cflag |= BOTHER;
  tio.c_ispeed = static_cast<speed_t>(baud);
  tio.c_ospeed = static_cast<speed_t>(baud);
  if (ioctl(fd, TCSETS2, &tio) != 0) return errno;
  return 0;
}

}  // namespace tentacle::serial::detail
