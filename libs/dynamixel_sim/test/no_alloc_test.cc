// The servo peer and the plant allocate nothing per packet or per step: tentacle::alloc_counter
// replaces global operator new to count, and a bus cycle's worth of traffic (frames cut from
// bytes, Sync Write, Sync Read, Fast Sync Read, a Read, a bad-CRC frame) plus the firmware and
// plant steps run a thousand times inside the counted region. Its own binary, so the replacement
// touches no other test.
#include <gtest/gtest.h>

#include <array>
#include <string>

#include "alloc_counter.h"
#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel/protocol.h"
#include "tentacle/dynamixel_sim/endpoint.h"
#include "tentacle/plant/plant.h"

namespace tentacle::dynamixel_sim {
namespace {

namespace xm = dynamixel::xm430;

TEST(CountingAllocator, SeesAnAllocation) {
  // The counter works in this binary, so the zeros below mean something.
  EXPECT_GE(tentacle::testing::AllocationsOfAProbe(), 1u);
}

TEST(NoAllocation, PacketsAndStepsAllocateNothing) {
  std::array<Servo, 2> servos{Servo({1}), Servo({2})};
  std::array<Servo*, 2> ptrs{&servos[0], &servos[1]};
  Endpoint endpoint(ptrs.data(), 2);
  FrameReader reader;
  dynamixel::Packet packet;
  plant::PlantParams params;
  params.object.present = true;
  plant::Plant plant(params);
  const std::uint8_t ids[2] = {1, 2};
  dynamixel::PacketBuffer sync_write, sync_read, fast_read, read, bad;
  std::uint8_t goals[8];
  dynamixel::PutU32(goals, 40);
  dynamixel::PutU32(goals + 4, static_cast<std::uint32_t>(-40));
  dynamixel::EncodeSyncWrite(xm::kGoalVelocity.address, 4, ids, goals, 2, sync_write);
  dynamixel::EncodeSyncRead(xm::kStateBlockAddress, xm::kStateBlockSize, ids, 2, sync_read);
  dynamixel::EncodeFastSyncRead(xm::kStateBlockAddress, xm::kStateBlockSize, ids, 2, fast_read);
  dynamixel::EncodeRead(1, xm::kHardwareErrorStatus.address, 1, read);
  dynamixel::EncodePing(2, bad);
  bad.bytes[bad.size - 1] ^= 1;
  const std::uint8_t velocity_mode = xm::kVelocityMode, on = 1;
  for (auto* servo : ptrs) {
    servo->Write(xm::kOperatingMode.address, &velocity_mode, 1);
    servo->Write(xm::kTorqueEnable.address, &on, 1);
  }

  std::size_t replies = 0;
  std::int64_t now_ns = 0;
  const tentacle::testing::AllocationCounter counter;
  for (int i = 0; i < 1000; ++i) {
    for (const auto* buffer : {&sync_write, &sync_read, &fast_read, &read, &bad}) {
      reader.Feed(buffer->data(), buffer->size);
      Frame frame;
      while (reader.Next(frame, packet)) {
        replies += frame.kind == Frame::Kind::kPacket ? endpoint.Handle(packet, now_ns)
                                                      : endpoint.HandleBadCrc(frame.id);
      }
    }
    std::array<plant::MotorInput, 2> inputs{servos[0].MotorCommand(), servos[1].MotorCommand()};
    plant.Step(inputs, 1e-3);
    now_ns += 1'000'000;
    for (int k = 0; k < 2; ++k)
      servos[k].Tick(plant.motor(k), plant.supply_voltage_v(), 1e-3, now_ns);
  }
  const std::size_t allocations = counter.count();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(replies, 1000u * (2 + 1 + 1 + 1));
  EXPECT_GT(plant.motor(0).position_rad, 0.5);
}

}  // namespace
}  // namespace tentacle::dynamixel_sim
