// The latency timer of a USB-serial adapter (FTDI's ftdi_sio and its kind): the adapter holds
// received bytes up to this long before it sends a short USB packet, 16 ms by default, which on
// its own would cap a request-reply bus at one cycle per 16 ms. Linux exposes it as
// /sys/bus/usb-serial/devices/ttyUSB*/latency_timer; root (or a udev rule, deploy/udev/) can set
// it to 1 ms. Pseudo-terminals, UARTs and CDC-ACM adapters have none.
#pragma once

#include <string>

namespace tentacle::serial {

struct LatencyTimer {
  bool present = false;   ///< the device is a USB-serial adapter with a latency timer
  std::string attribute;  ///< its sysfs file
  int before_ms = -1;     ///< the value found
  int after_ms = -1;      ///< the value now (before_ms when it could not be changed)
  std::string problem;    ///< why it is still above the target, and how to lower it; "" if not
};

/// Reads the latency timer of the adapter behind `device` (a path such as /dev/ttyUSB0 or a
/// /dev/serial/by-id/... link to it) and lowers it to `target_ms` when it is higher and the
/// process may write it. `sysfs_root` is "/sys" except in tests. Never throws.
LatencyTimer LowerLatencyTimer(const std::string& device, int target_ms = 1,
                               const std::string& sysfs_root = "/sys");

}  // namespace tentacle::serial
