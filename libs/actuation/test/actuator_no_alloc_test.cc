// The bus loop's hot path never touches the heap: in steady state (ACTIVE, commands coming, the
// slow reads going on) neither a full cycle nor a fresh command's goal allocates.
#include <gtest/gtest.h>

#include <memory>

#include "alloc_counter.h"
#include "mock_servo_pair.h"
#include "tentacle/actuation/actuator.h"

namespace tentacle::actuation {
namespace {

TEST(ActuatorHeap, CountingAllocatorSeesAllocations) {
  // The counter must be live, or the zero below proves nothing.
  const tentacle::testing::AllocationCounter counter;
  void* p = ::operator new(64);  // a call, not a new-expression, so it cannot be elided
  ::operator delete(p);
  EXPECT_GE(counter.count(), 1u);
}

TEST(ActuatorHeap, StepsInSteadyStateNeverAllocate) {
  testing::ScriptedClock clock;
  testing::MockServoPair servos(clock);
  servos.record_writes = false;
  const ActuatorConfig config;
  Actuator actuator(config, servos, clock);
  ActuatorInput input;
  input.control_alive = true;
  auto command = [&](double velocity_rad_s) {
    input.command.velocity_rad_s = velocity_rad_s;
    input.command.enable = true;
    input.command.received_s = clock.MonotonicS();
    input.command.origin_time_ns = clock.RealtimeNs() - 1'000'000;
    ++input.command_count;
  };
  std::int64_t next_ns = actuator.Step(input).next_step_ns;  // configures: logs, allocates
  ASSERT_EQ(actuator.lifecycle(), Lifecycle::kActive);
  int published = 0, fresh = 0;
  const tentacle::testing::AllocationCounter counter;
  for (int i = 0; i < 2000; ++i) {  // 4 s: 40 slow reads
    clock.Advance(500'000);         // a fresh command between the slots
    command(i % 400 < 200 ? 1.0 : -0.5);
    if (!actuator.Step(input).publish) ++fresh;
    clock.AdvanceTo(next_ns);  // the slot
    servos.position_rad[0] += 1e-3 * input.command.velocity_rad_s;
    const StepOutput& out = actuator.Step(input);
    if (out.publish) ++published;
    next_ns = out.next_step_ns;
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(published, 2000);
  EXPECT_EQ(fresh, 2000);
  EXPECT_GE(servos.health_reads, 39);
  EXPECT_EQ(actuator.lifecycle(), Lifecycle::kActive);
}

}  // namespace
}  // namespace tentacle::actuation
