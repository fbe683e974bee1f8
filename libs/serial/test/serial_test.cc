// The serial port against a pty: raw bytes both ways, every baud rate of the servos, timeouts,
// and a device that disappears.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "tentacle/serial/latency_timer.h"
#include "tentacle/serial/pty.h"
#include "tentacle/serial/serial_port.h"

namespace tentacle::serial {
namespace {

using std::chrono::milliseconds;

TEST(SerialPort, RawBytesBothWaysOverAPty) {
  Pty pty(::testing::TempDir() + "/tentacle_serial_test_link");
  SerialPort port(pty.device_path(), 1'000'000);
  // Every byte value, including the ones a cooked terminal would interpret (^C, ^D, CR, XON).
  std::vector<std::uint8_t> all(256);
  for (int i = 0; i < 256; ++i) all[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
  ASSERT_EQ(::write(pty.master_fd(), all.data(), all.size()), 256);
  std::vector<std::uint8_t> got;
  std::uint8_t buffer[512];
  while (got.size() < 256) {
    std::size_t n = port.Read(buffer, sizeof(buffer), milliseconds(500));
    ASSERT_GT(n, 0u) << "timed out after " << got.size() << " bytes";
    got.insert(got.end(), buffer, buffer + n);
  }
  EXPECT_EQ(got, all);
  port.Write(all.data(), all.size());
  std::vector<std::uint8_t> back;
  for (int tries = 0; tries < 100 && back.size() < 256; ++tries) {
    ssize_t n = ::read(pty.master_fd(), buffer, sizeof(buffer));
    if (n > 0)
      back.insert(back.end(), buffer, buffer + n);
    else
      usleep(1000);
  }
  EXPECT_EQ(back, all);
}

TEST(SerialPort, AcceptsEveryServoBaudRate) {
  Pty pty;
  SerialPort port(pty.device_path(), 57'600);
  for (int baud : {9600, 57'600, 115'200, 1'000'000, 2'000'000, 3'000'000, 4'000'000, 4'500'000}) {
    EXPECT_NO_THROW(port.SetBaud(baud)) << baud;
    EXPECT_EQ(port.baud(), baud);
  }
  EXPECT_THROW(port.SetBaud(100), SerialError);
}

TEST(SerialPort, ReadTimesOutWithoutData) {
  Pty pty;
  SerialPort port(pty.device_path(), 1'000'000);
  std::uint8_t buffer[16];
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(port.Read(buffer, sizeof(buffer), milliseconds(50)), 0u);
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(45));
}

TEST(SerialPort, DisappearingDeviceIsAnErrorNotAHang) {
  auto pty = std::make_unique<Pty>();
  SerialPort port(pty->device_path(), 1'000'000);
  pty.reset();  // the simulator (or the USB adapter) goes away
  std::uint8_t buffer[16];
  try {
    port.Read(buffer, sizeof(buffer), milliseconds(1000));
    FAIL() << "read on a vanished device returned";
  } catch (const SerialError& error) {
    EXPECT_NE(std::string(error.what()).find("disappeared"), std::string::npos) << error.what();
  }
}

TEST(SerialPort, MissingDeviceNamesThePath) {
  try {
    SerialPort port("/dev/tentacle-no-such-port", 57'600);
    FAIL();
  } catch (const SerialError& error) {
    EXPECT_NE(std::string(error.what()).find("/dev/tentacle-no-such-port"), std::string::npos);
  }
}

// A fake sysfs: /dev/serial/by-id-style link -> ttyUSB7, whose latency_timer reads 16.
struct FakeAdapter {
  std::filesystem::path root =
      std::filesystem::temp_directory_path() / ("tentacle-sysfs-" + std::to_string(::getpid()));
  std::filesystem::path attribute = root / "bus/usb-serial/devices/ttyUSB7/latency_timer";
  std::filesystem::path device = root / "dev/ttyUSB7";
  std::filesystem::path link = root / "dev/usb-FTDI_FT232R-if00-port0";
  FakeAdapter() {
    std::filesystem::create_directories(attribute.parent_path());
    std::filesystem::create_directories(device.parent_path());
    std::ofstream(device).put('\0');
    std::filesystem::create_symlink(device, link);
  }
  ~FakeAdapter() { std::filesystem::remove_all(root); }
  int Value() const {
    int value = -1;
    std::ifstream(attribute) >> value;
    return value;
  }
};

TEST(LatencyTimer, LowersAnFtdiTimerThroughTheDeviceLink) {
  FakeAdapter adapter;
  std::ofstream(adapter.attribute) << "16\n";
  const LatencyTimer timer = LowerLatencyTimer(adapter.link.string(), 1, adapter.root.string());
  EXPECT_TRUE(timer.present);
  EXPECT_EQ(timer.attribute, adapter.attribute.string());
  EXPECT_EQ(timer.before_ms, 16);
  EXPECT_EQ(timer.after_ms, 1);
  EXPECT_EQ(timer.problem, "");
  EXPECT_EQ(adapter.Value(), 1);
  // Already low: left alone.
  const LatencyTimer again = LowerLatencyTimer(adapter.device.string(), 1, adapter.root.string());
  EXPECT_EQ(again.before_ms, 1);
  EXPECT_EQ(again.after_ms, 1);
}

TEST(LatencyTimer, AnUnwritableTimerSaysHowToLowerIt) {
  FakeAdapter adapter;
  // /proc/self/stat starts with a number above 1 and refuses writes even from root.
  std::filesystem::create_symlink("/proc/self/stat", adapter.attribute);
  const LatencyTimer timer = LowerLatencyTimer(adapter.link.string(), 1, adapter.root.string());
  ASSERT_TRUE(timer.present);
  EXPECT_GT(timer.before_ms, 1);
  EXPECT_EQ(timer.after_ms, timer.before_ms);
  EXPECT_NE(timer.problem.find("cannot be written"), std::string::npos) << timer.problem;
  EXPECT_NE(timer.problem.find("sudo tee " + adapter.attribute.string()), std::string::npos);
  EXPECT_NE(timer.problem.find("deploy/udev/"), std::string::npos);
}

TEST(LatencyTimer, APseudoTerminalHasNone) {
  Pty pty;
  const LatencyTimer timer = LowerLatencyTimer(pty.slave_path());
  EXPECT_FALSE(timer.present);
  EXPECT_EQ(timer.problem, "");
  EXPECT_FALSE(LowerLatencyTimer("/nonexistent/ttyUSB0").present);
}

}  // namespace
}  // namespace tentacle::serial
