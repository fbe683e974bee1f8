// Unit tests of the participant setup shared by Node and the benchmark's bare path (no
// participant is created): domain and transport resolution, and the transports of each kind.
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include "tentacle/transport/participant.h"

namespace tentacle::transport {
namespace {

using eprosima::fastdds::dds::DomainParticipantQos;
using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;

// Restores an environment variable when the test ends.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) {
      old_ = old;
      had_ = true;
    }
    if (value != nullptr) {
      setenv(name, value, 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (had_) {
      setenv(name_, old_.c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

TEST(Participant, ResolvesTheDomainFromTheRequestOrTheEnvironment) {
  ScopedEnv env("TENTACLE_DOMAIN", "17");
  EXPECT_EQ(ResolveDomain(5), 5);
  EXPECT_EQ(ResolveDomain(-1), 17);
  EXPECT_THROW(ResolveDomain(233), TransportError);
  ScopedEnv bad("TENTACLE_DOMAIN", "seven");
  try {
    ResolveDomain(-1);
    FAIL() << "a non-numeric TENTACLE_DOMAIN was accepted";
  } catch (const TransportError& error) {
    EXPECT_NE(std::string(error.what()).find("seven"), std::string::npos) << error.what();
  }
  ScopedEnv unset("TENTACLE_DOMAIN", nullptr);
  EXPECT_EQ(ResolveDomain(-1), 0);
}

TEST(Participant, ResolvesTheTransportFromTheRequestOrTheEnvironment) {
  ScopedEnv env("TENTACLE_TRANSPORT", "shm");
  EXPECT_EQ(ResolveTransport("udp"), TransportKind::kUdp);
  EXPECT_EQ(ResolveTransport(""), TransportKind::kShm);
  ScopedEnv unset("TENTACLE_TRANSPORT", nullptr);
  EXPECT_EQ(ResolveTransport(""), TransportKind::kLocal);
  try {
    ResolveTransport("tcp");
    FAIL() << "transport 'tcp' was accepted";
  } catch (const TransportError& error) {
    EXPECT_NE(std::string(error.what()).find("'tcp'"), std::string::npos) << error.what();
  }
  for (auto kind : {TransportKind::kLocal, TransportKind::kShm, TransportKind::kLoopback,
                    TransportKind::kUdp}) {
    EXPECT_EQ(ParseTransport(TransportName(kind)), kind);
  }
}

// The shared-memory and loopback-UDP descriptors of `qos`, null when absent.
struct Transports {
  const SharedMemTransportDescriptor* shm = nullptr;
  const UDPv4TransportDescriptor* udp = nullptr;
  std::size_t count = 0;
};
Transports Find(const DomainParticipantQos& qos) {
  Transports found;
  for (const auto& descriptor : qos.transport().user_transports) {
    ++found.count;
    if (auto* shm = dynamic_cast<const SharedMemTransportDescriptor*>(descriptor.get())) {
      found.shm = shm;
    }
    if (auto* udp = dynamic_cast<const UDPv4TransportDescriptor*>(descriptor.get())) {
      found.udp = udp;
    }
  }
  return found;
}

TEST(Participant, EachKindGetsItsTransports) {
  struct Expected {
    TransportKind kind;
    bool builtin;  // Fast DDS's own UDP on every interface plus shared memory
    bool shm;      // our shared-memory transport, 4 MiB segments
    bool udp;      // our UDP restricted to 127.0.0.1, with unicast discovery to it
  };
  for (const Expected& expected : {Expected{TransportKind::kLocal, false, true, true},
                                   Expected{TransportKind::kShm, false, true, false},
                                   Expected{TransportKind::kLoopback, false, false, true},
                                   Expected{TransportKind::kUdp, true, false, false}}) {
    SCOPED_TRACE(std::string(TransportName(expected.kind)));
    DomainParticipantQos qos;
    EXPECT_EQ(ApplyTransport(qos, expected.kind), expected.kind);
    const Transports found = Find(qos);
    EXPECT_EQ(qos.transport().use_builtin_transports, expected.builtin);
    EXPECT_EQ(found.count, std::size_t{expected.shm} + std::size_t{expected.udp});
    ASSERT_EQ(found.shm != nullptr, expected.shm);
    if (expected.shm) {
      EXPECT_EQ(found.shm->segment_size(), 4u * 1024 * 1024);
    }
    ASSERT_EQ(found.udp != nullptr, expected.udp);
    const auto& peers = qos.wire_protocol().builtin.initialPeersList;
    if (!expected.udp) {
      EXPECT_EQ(peers.size(), 0u);
      continue;
    }
    ASSERT_EQ(found.udp->interfaceWhiteList.size(), 1u);
    EXPECT_EQ(found.udp->interfaceWhiteList[0], "127.0.0.1");
    EXPECT_EQ(found.udp->maxInitialPeersRange, 64u);
    ASSERT_EQ(peers.size(), 1u);
    EXPECT_EQ(peers.begin()->address[12], 127);
    EXPECT_EQ(peers.begin()->address[15], 1);
  }
}

// No room for shared memory (here: a directory that does not exist, so its room cannot be read):
// the default kind falls back to UDP on 127.0.0.1, kUdp to plain UDP, and kShm, which has no
// other transport, is an error naming the directory.
TEST(Participant, WithNoRoomForSharedMemoryOnlyUdpIsUsed) {
  const std::string dir = "/nonexistent/tentacle-shm";
  {
    DomainParticipantQos qos;
    EXPECT_EQ(ApplyTransport(qos, TransportKind::kLocal, dir), TransportKind::kLoopback);
    const Transports found = Find(qos);
    EXPECT_FALSE(qos.transport().use_builtin_transports);
    EXPECT_EQ(found.count, 1u);
    EXPECT_EQ(found.shm, nullptr);
    ASSERT_NE(found.udp, nullptr);
    EXPECT_EQ(found.udp->interfaceWhiteList.size(), 1u);
  }
  {
    DomainParticipantQos qos;
    EXPECT_EQ(ApplyTransport(qos, TransportKind::kUdp, dir), TransportKind::kUdp);
    const Transports found = Find(qos);
    EXPECT_FALSE(qos.transport().use_builtin_transports);
    EXPECT_EQ(found.count, 1u);
    EXPECT_EQ(found.shm, nullptr);
    ASSERT_NE(found.udp, nullptr);
    EXPECT_TRUE(found.udp->interfaceWhiteList.empty());
  }
  DomainParticipantQos qos;
  try {
    ApplyTransport(qos, TransportKind::kShm, dir);
    FAIL() << "no error";
  } catch (const TransportError& error) {
    EXPECT_NE(std::string(error.what()).find(dir), std::string::npos) << error.what();
  }
}

TEST(Participant, AMissingProfilesFileIsAnErrorNamingIt) {
  try {
    LoadProfiles("/nonexistent/tentacle-profiles.xml");
    FAIL() << "a missing profiles file was accepted";
  } catch (const TransportError& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/tentacle-profiles.xml"),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace tentacle::transport
