// Allocation counting for the tests that prove a per-sample path never touches the heap. Linking
// tentacle::alloc_counter (an object library, so its object file is always linked in) replaces
// every replaceable global operator new and delete of the test binary with versions that count
// each allocation and forward to malloc/free. A test builds what it needs, then counts the
// allocations of the code under test with an AllocationCounter, after a control test has shown
// that the counter sees an allocation (otherwise a zero proves nothing).
#pragma once

#include <cstddef>

namespace tentacle::testing {

/// Calls of any global operator new (plain, array, nothrow and aligned forms) since the program
/// started, from every thread.
std::size_t AllocationCount() noexcept;

/// Counts the allocations made since its construction.
class AllocationCounter {
 public:
  AllocationCounter() noexcept : start_(AllocationCount()) {}
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  /// Global operator new calls since construction.
  std::size_t count() const noexcept { return AllocationCount() - start_; }

 private:
  std::size_t start_;
};

/// The control: allocates one object through the global operator new (in a way the compiler
/// cannot elide) and returns how many allocations the counter saw, so a test can show the
/// replacements are linked into its binary before it trusts a zero.
std::size_t AllocationsOfAProbe();

}  // namespace tentacle::testing
