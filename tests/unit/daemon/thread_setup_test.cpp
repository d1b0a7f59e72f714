#include "yawscan/daemon/rt/thread_setup.hpp"

#include <pthread.h>
#include <sched.h>

#include <gtest/gtest.h>

#include <thread>

namespace yawscan::daemon {
namespace {

TEST(ThreadSetup, AffinityPinsTheCallingThread) {
  std::thread t([] {
    ASSERT_TRUE(set_cpu_affinity({0}));
    EXPECT_EQ(::sched_getcpu(), 0);
  });
  t.join();
}

TEST(ThreadSetup, ImpossibleCpuIsAnErrorNotACrash) {
  std::thread t([] {
    auto r = set_cpu_affinity({4000});
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, core::ErrorCode::kInvalidArgument);
  });
  t.join();
}

TEST(ThreadSetup, FifoEitherAppliesOrIsRefusedWithPermission) {
  std::thread t([] {
    auto r = set_fifo_priority(10);
    int policy = -1;
    sched_param p{};
    pthread_getschedparam(pthread_self(), &policy, &p);
    if (r) {
      EXPECT_EQ(policy, SCHED_FIFO);
      EXPECT_EQ(p.sched_priority, 10);
    } else {
      EXPECT_EQ(r.error().code, core::ErrorCode::kPermission);
      EXPECT_EQ(policy, SCHED_OTHER);
    }
  });
  t.join();
}

TEST(ThreadSetup, ApplySpecReportsWhatItCouldNotDo) {
  std::thread t([] {
    config::ThreadSpec spec;
    spec.policy = config::SchedPolicy::kOther;
    spec.cpus = {1023};  // no such CPU here
    const ThreadSetupResult r = apply_thread_spec("test_thread", spec, 64 * 1024);
    EXPECT_FALSE(r.realtime);
    EXPECT_TRUE(r.sched_error.empty());
    EXPECT_FALSE(r.pinned);
    EXPECT_FALSE(r.affinity_error.empty());
    char name[16] = {};
    pthread_getname_np(pthread_self(), name, sizeof name);
    EXPECT_STREQ(name, "test_thread");
  });
  t.join();
}

TEST(ThreadSetup, ThreadNameIsTruncatedToTheKernelLimit) {
  std::thread t([] {
    EXPECT_TRUE(set_thread_name("a_very_long_thread_name_indeed"));
    char name[16] = {};
    pthread_getname_np(pthread_self(), name, sizeof name);
    EXPECT_STREQ(name, "a_very_long_thr");
  });
  t.join();
}

TEST(MemorySetup, PrefaultsTheHeapWithoutLocking) {
  config::MemoryConfig m;
  m.lock = false;
  m.prefault_heap_mib = 2;
  const MemorySetupResult r = setup_memory(m);
  EXPECT_FALSE(r.locked);
  EXPECT_TRUE(r.lock_error.empty());
  EXPECT_EQ(r.heap_prefaulted_bytes, 2u << 20);
}

}  // namespace
}  // namespace yawscan::daemon
