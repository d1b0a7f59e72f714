// Proves the real-time hand-offs allocate nothing once constructed: this binary replaces the
// global operator new/delete with counting versions.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "yawscan/daemon/rt/periodic_loop.hpp"
#include "yawscan/daemon/rt/rt_log.hpp"
#include "yawscan/daemon/rt/spsc_ring.hpp"

namespace {
std::atomic<long> g_allocations{0};
int* volatile g_escape = nullptr;  // keeps the optimiser from eliding the probe allocation
}  // namespace

// The replacements pair malloc with free; g++ cannot see that and warns about the pairing.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace yawscan::daemon {
namespace {

struct Sample {
  std::int64_t t;
  double values[6];
};

// Counts allocations made by `f`.
template <class F>
long allocations_in(F&& f) {
  const long before = g_allocations.load();
  f();
  return g_allocations.load() - before;
}

TEST(RtAllocation, CountingOperatorNewSeesAllocations) {
  // Guards against a counter that cannot fail.
  EXPECT_GE(allocations_in([] {
              g_escape = new int(3);
              delete g_escape;
            }),
            1);
}

TEST(RtAllocation, RingHandOffAllocatesNothing) {
  SpscRing<Sample> ring(128);
  Sample out{};
  const long n = allocations_in([&] {
    for (int round = 0; round < 1000; ++round) {
      for (int i = 0; i < 100; ++i) ring.try_push(Sample{i, {}});
      while (ring.try_pop(out)) {
      }
    }
    for (int i = 0; i < 200; ++i) ring.try_push(Sample{i, {}});  // includes refusals when full
  });
  EXPECT_EQ(n, 0);
  EXPECT_GT(ring.counters().dropped, 0u);
}

TEST(RtAllocation, RtLogAllocatesNothing) {
  RtLog log(64);
  const long n = allocations_in([&] {
    for (int i = 0; i < 500; ++i) {
      log.log(core::mono_from_ns(i), config::LogLevel::kWarn, "cycle {} took {} us on {}", i, 1.5,
              "cpu0");
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(log.ring().counters().pushed, 64u);
}

TEST(RtAllocation, PeriodicLoopAllocatesNothing) {
  PeriodicLoop loop(std::chrono::microseconds(200));
  std::atomic<bool> stop{false};
  int cycles = 0;
  const long n = allocations_in([&] {
    loop.run(stop, [&](core::MonoTime) {
      if (++cycles == 20) stop.store(true);
    });
  });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(cycles, 20);
}

}  // namespace
}  // namespace yawscan::daemon
