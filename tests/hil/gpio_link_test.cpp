// GPIO over the simulated user-space chip: the user backend against SimGpioChip (requests,
// refusals, fan-out, hang-ups), and the daemon's GpioLink end to end (edges in order with the
// simulator's stamps, sequence gaps, the configured edge only, outputs, ring drops, the chip
// vanishing and coming back, and an rx step that allocates nothing).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <new>
#include <string>
#include <thread>

#include "yawscan/daemon/gpio_link.hpp"
#include "yawscan/daemon/rt/clock.hpp"
#include "yawscan/drivers/gpio/gpio_chip.hpp"
#include "yawscan/sim/sim_gpio_chip.hpp"

namespace {
// Allocation counting for the rx test: only on a thread that asks for it.
thread_local bool t_counting = false;
thread_local long t_allocations = 0;
}  // namespace

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (t_counting) ++t_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace yawscan {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;
namespace gpio = drivers::gpio;

const std::string kIndex = "SCANDRIVE_INDEX";
const std::string kEnable = "SCANDRIVE_ENABLE";
const std::string kLamp = "STATUS_LAMP";

// A chip name no other test process uses (abstract socket names are per network namespace).
std::string unique_chip() {
  static int n = 0;
  return "hil-" + std::to_string(::getpid()) + "-" + std::to_string(++n);
}

bool wait_for(const std::function<bool()>& done, std::chrono::milliseconds timeout = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

std::unique_ptr<sim::SimGpioChip> open_sim(const std::string& name,
                                           std::vector<std::string> lines = {kIndex, kEnable,
                                                                             kLamp}) {
  auto chip = sim::SimGpioChip::open(name, std::move(lines));
  EXPECT_TRUE(chip.has_value()) << chip.error().message;
  if (!chip) return nullptr;
  (*chip)->start();
  return std::move(*chip);
}

// ---- the user backend against the simulated chip ----

TEST(UserGpioChip, EdgesOfARequestedInputArriveWithStampsAndSequence) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  auto chip = gpio::open_user_gpio_chip(name, "test");
  ASSERT_TRUE(chip.has_value()) << chip.error().message;
  auto h = (*chip)->request_edges(kIndex, gpio::EdgeSelect::kBoth);
  ASSERT_TRUE(h.has_value()) << h.error().message;
  sim->edge(kIndex, core::mono_from_ns(1000), true);
  sim->edge(kIndex, core::mono_from_ns(2000), false);
  sim->edge(kLamp, core::mono_from_ns(3000), true);  // not requested: not sent
  std::array<gpio::GpioEdge, 8> out{};
  std::size_t got = 0;
  ASSERT_TRUE(wait_for([&] {
    got += (*chip)->read_edges(std::span(out).subspan(got));
    return got >= 2;
  }));
  EXPECT_EQ(core::to_ns(out[0].time), 1000);
  EXPECT_TRUE(out[0].rising);
  EXPECT_EQ(out[0].seq, 1u);
  EXPECT_EQ(out[0].line, *h);
  EXPECT_EQ(core::to_ns(out[1].time), 2000);
  EXPECT_FALSE(out[1].rising);
  EXPECT_EQ(out[1].seq, 2u);
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ((*chip)->read_edges(out), 0u);
  EXPECT_EQ(sim->counters().events_sent, 2u);
}

TEST(UserGpioChip, TwoHostsWatchingOneInputBothGetEveryEdge) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  auto a = gpio::open_user_gpio_chip(name, "a");
  auto b = gpio::open_user_gpio_chip(name, "b");
  ASSERT_TRUE(a && b);
  ASSERT_TRUE((*a)->request_edges(kIndex, gpio::EdgeSelect::kRising));
  ASSERT_TRUE((*b)->request_edges(kIndex, gpio::EdgeSelect::kRising));
  for (int i = 1; i <= 5; ++i) sim->edge(kIndex, core::mono_from_ns(i * 100), true);
  for (auto* c : {&*a, &*b}) {
    std::array<gpio::GpioEdge, 8> out{};
    std::size_t got = 0;
    ASSERT_TRUE(wait_for([&] {
      got += (*c)->read_edges(std::span(out).subspan(got));
      return got >= 5;
    }));
    for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(out[i].seq, i + 1);
  }
}

TEST(UserGpioChip, AnOutputHeldByOneHostIsBusyForAnotherAndNamesTheHolder) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  auto a = gpio::open_user_gpio_chip(name, "holder");
  auto b = gpio::open_user_gpio_chip(name, "other");
  ASSERT_TRUE(a && b);
  ASSERT_TRUE((*a)->request_output(kEnable, true));
  EXPECT_TRUE(sim->output(kEnable));  // the initial value is driven at once
  auto refused = (*b)->request_output(kEnable, false);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, core::ErrorCode::kUnavailable);
  EXPECT_THAT(refused.error().message, HasSubstr("'holder'"));
  EXPECT_THAT(refused.error().message, HasSubstr(kEnable));
  EXPECT_TRUE(sim->output(kEnable));
  // The holder hanging up releases the line (its value stays, as with gpiolib).
  a->reset();
  ASSERT_TRUE(wait_for([&] { return sim->holders(kEnable) == 0; }));
  EXPECT_TRUE((*b)->request_output(kEnable, false).has_value());
  EXPECT_FALSE(sim->output(kEnable));
}

TEST(UserGpioChip, UnknownLineIsRefusedWithTheLinesThereAre) {
  const std::string name = unique_chip();
  auto sim = open_sim(name, {kIndex});
  auto chip = gpio::open_user_gpio_chip(name);
  ASSERT_TRUE(chip.has_value());
  auto r = (*chip)->request_output("NO_SUCH_LINE", false);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, core::ErrorCode::kNotFound);
  EXPECT_THAT(r.error().message, HasSubstr("NO_SUCH_LINE"));
  EXPECT_THAT(r.error().message, HasSubstr("lines: " + kIndex));
  EXPECT_EQ(sim->counters().refused, 1u);
}

TEST(UserGpioChip, SetOutputReachesTheSimulator) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  auto chip = gpio::open_user_gpio_chip(name);
  ASSERT_TRUE(chip.has_value());
  auto h = (*chip)->request_output(kLamp, false);
  ASSERT_TRUE(h.has_value());
  ASSERT_TRUE((*chip)->set_output(*h, true));
  EXPECT_TRUE(wait_for([&] { return sim->output(kLamp); }));
  ASSERT_TRUE((*chip)->set_output(*h, false));
  EXPECT_TRUE(wait_for([&] { return !sim->output(kLamp); }));
  EXPECT_FALSE((*chip)->set_output(*h + 7, true).has_value());  // not a requested output
}

TEST(UserGpioChip, TheChipVanishingIsSeenAsLost) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  auto chip = gpio::open_user_gpio_chip(name);
  ASSERT_TRUE(chip.has_value());
  ASSERT_TRUE((*chip)->request_edges(kIndex, gpio::EdgeSelect::kRising));
  sim.reset();
  std::array<gpio::GpioEdge, 4> out{};
  EXPECT_TRUE(wait_for([&] {
    (*chip)->read_edges(out);
    return (*chip)->lost();
  }));
}

// ---- GpioLink over the user backend ----

config::GpioConfig link_config(const std::string& chip) {
  config::GpioConfig c;
  c.backend = config::GpioBackend::kUser;
  c.chip = chip;
  c.index_line = kIndex;
  c.enable_line = kEnable;
  c.lamp_line = kLamp;
  c.reconnect_ms = 50;
  c.ring_capacity = 256;
  return c;
}

// Runs GpioLink::rx_step every millisecond, as gpio_rx would.
class RxThread {
 public:
  explicit RxThread(daemon::GpioLink& link)
      : thread_([this, &link] {
          while (running_.load()) {
            link.rx_step(daemon::mono_now(), log_);
            daemon::LogRecord r;
            while (log_.ring().try_pop(r)) ++records_;
            std::this_thread::sleep_for(1ms);
          }
        }) {}
  ~RxThread() {
    running_.store(false);
    thread_.join();
  }
  std::uint64_t records() const { return records_.load(); }

 private:
  daemon::RtLog log_{64};
  std::atomic<bool> running_{true};
  std::atomic<std::uint64_t> records_{0};
  std::thread thread_;
};

bool connected(const daemon::GpioLink& link) { return link.status()["state"] == "connected"; }

std::vector<daemon::IndexEdge> pop_edges(daemon::GpioLink& link, std::size_t n) {
  std::vector<daemon::IndexEdge> out;
  wait_for([&] {
    daemon::IndexEdge e;
    while (out.size() < n && link.ring().try_pop(e)) out.push_back(e);
    return out.size() >= n;
  });
  return out;
}

TEST(GpioLinkHil, EdgesArriveInOrderWithTheSimulatorsTimestamps) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  daemon::GpioLink link(link_config(name));
  RxThread rx(link);
  link.start();
  ASSERT_TRUE(wait_for([&] { return connected(link); })) << link.status().dump();
  const core::MonoTime t0 = daemon::mono_now() - 1s;
  for (int i = 0; i < 20; ++i) sim->edge(kIndex, t0 + i * 10ms, true);
  const auto edges = pop_edges(link, 20);
  ASSERT_EQ(edges.size(), 20u);
  for (std::size_t i = 0; i < edges.size(); ++i) {
    EXPECT_EQ(edges[i].time, t0 + static_cast<int>(i) * 10ms);
    EXPECT_TRUE(edges[i].rising);
    EXPECT_EQ(edges[i].seq, i + 1);
  }
  const auto s = link.status();
  EXPECT_EQ(s["edges"], 20);
  EXPECT_EQ(s["lost_edges"], 0);
  EXPECT_EQ(s["future_stamps"], 0);
  EXPECT_NEAR(s["period_s"].get<double>(), 0.010, 1e-9);
  EXPECT_NEAR(s["rate_hz"].get<double>(), 100.0, 1e-6);
  EXPECT_GE(s["last_edge_age_s"].get<double>(), 0.8);
  EXPECT_EQ(s["lines"]["index"], kIndex);
  link.stop();
}

TEST(GpioLinkHil, OnlyTheConfiguredEdgeIsDelivered) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  auto cfg = link_config(name);
  cfg.index_edge = config::Edge::kFalling;
  daemon::GpioLink link(cfg);
  RxThread rx(link);
  link.start();
  ASSERT_TRUE(wait_for([&] { return connected(link); })) << link.status().dump();
  const core::MonoTime t0 = daemon::mono_now() - 1s;
  for (int i = 0; i < 10; ++i) sim->edge(kIndex, t0 + i * 1ms, i % 2 == 0);  // rise, fall, ...
  const auto edges = pop_edges(link, 5);
  ASSERT_EQ(edges.size(), 5u);
  for (std::size_t i = 0; i < edges.size(); ++i) {
    EXPECT_FALSE(edges[i].rising);
    EXPECT_EQ(edges[i].time, t0 + static_cast<int>(2 * i + 1) * 1ms);
    EXPECT_EQ(edges[i].seq, i + 1);  // the rising edges are not "lost": never requested
  }
  EXPECT_EQ(link.status()["lost_edges"], 0);
}

TEST(GpioLinkHil, SequenceGapsAreCountedAsLostEdges) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  daemon::GpioLink link(link_config(name));
  RxThread rx(link);
  link.start();
  ASSERT_TRUE(wait_for([&] { return connected(link); })) << link.status().dump();
  const core::MonoTime t0 = daemon::mono_now() - 1s;
  sim->edge(kIndex, t0, true);
  sim->lose_next_edges(kIndex, 3);
  for (int i = 1; i <= 5; ++i) sim->edge(kIndex, t0 + i * 1ms, true);  // 1..3 lost, 4, 5 sent
  const auto edges = pop_edges(link, 3);
  ASSERT_EQ(edges.size(), 3u);
  EXPECT_EQ(edges[0].seq, 1u);
  EXPECT_EQ(edges[1].seq, 5u);  // the gap shows in the ring too
  EXPECT_EQ(edges[1].time, t0 + 4ms);
  EXPECT_EQ(edges[2].seq, 6u);
  EXPECT_EQ(link.status()["lost_edges"], 3);
  EXPECT_EQ(sim->counters().events_lost, 3u);
}

TEST(GpioLinkHil, AFullRingDropsTheNewestAndCountsIt) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  auto cfg = link_config(name);
  cfg.ring_capacity = 4;
  daemon::GpioLink link(cfg);
  RxThread rx(link);
  link.start();
  ASSERT_TRUE(wait_for([&] { return connected(link); })) << link.status().dump();
  const core::MonoTime t0 = daemon::mono_now() - 1s;
  for (int i = 0; i < 10; ++i) sim->edge(kIndex, t0 + i * 1ms, true);
  ASSERT_TRUE(wait_for([&] { return link.status()["edges"] == 10; }));
  EXPECT_EQ(link.status()["ring_dropped"], 6);
  const auto edges = pop_edges(link, 4);
  ASSERT_EQ(edges.size(), 4u);
  EXPECT_EQ(edges[0].seq, 1u);
  EXPECT_EQ(edges[3].seq, 4u);
}

TEST(GpioLinkHil, OutputsReachTheSimulatorAndAreLeftOffOnStop) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  daemon::GpioLink link(link_config(name));
  link.start();
  ASSERT_TRUE(wait_for([&] { return connected(link); })) << link.status().dump();
  EXPECT_FALSE(sim->output(kEnable));
  ASSERT_TRUE(link.set_enable(true));
  ASSERT_TRUE(link.set_lamp(true));
  EXPECT_TRUE(wait_for([&] { return sim->output(kEnable) && sim->output(kLamp); }));
  EXPECT_EQ(link.status()["outputs"]["enable"], true);
  ASSERT_TRUE(link.set_lamp(false));
  EXPECT_TRUE(wait_for([&] { return !sim->output(kLamp); }));
  EXPECT_TRUE(sim->output(kEnable));
  link.stop();
  EXPECT_TRUE(wait_for([&] { return !sim->output(kEnable) && sim->holders(kEnable) == 0; }));
  EXPECT_EQ(link.status()["outputs"]["enable"], nullptr);  // not held any more
}

TEST(GpioLinkHil, ValuesAskedForWhileDisconnectedAreAppliedOnConnect) {
  const std::string name = unique_chip();
  daemon::GpioLink link(link_config(name));
  link.start();
  ASSERT_TRUE(wait_for([&] { return link.status()["open_failures"].get<int>() >= 1; }));
  auto early = link.set_enable(true);
  ASSERT_FALSE(early.has_value());
  EXPECT_EQ(early.error().code, core::ErrorCode::kUnavailable);
  EXPECT_THAT(early.error().message, HasSubstr("goes on when it is"));
  auto sim = open_sim(name);
  ASSERT_TRUE(wait_for([&] { return connected(link); })) << link.status().dump();
  EXPECT_TRUE(sim->output(kEnable));  // requested at the value asked for
  EXPECT_FALSE(sim->output(kLamp));
  EXPECT_EQ(link.status()["reconnects"], 0);  // the first connection is no reconnect
}

TEST(GpioLinkHil, SimulatorVanishingAndReturningIsRecovered) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  daemon::GpioLink link(link_config(name));
  RxThread rx(link);
  link.start();
  ASSERT_TRUE(wait_for([&] { return connected(link); })) << link.status().dump();
  ASSERT_TRUE(link.set_enable(true));
  const core::MonoTime t0 = daemon::mono_now() - 1s;
  sim->edge(kIndex, t0, true);
  ASSERT_EQ(pop_edges(link, 1).size(), 1u);

  sim.reset();  // the simulator exits
  ASSERT_TRUE(wait_for([&] { return !connected(link); })) << link.status().dump();
  ASSERT_TRUE(wait_for([&] {
    return link.status()["error"].get<std::string>().find("not served") != std::string::npos;
  })) << link.status().dump();
  EXPECT_FALSE(link.set_lamp(true).has_value());  // not connected: remembered for later

  sim = open_sim(name);  // and comes back
  ASSERT_TRUE(wait_for([&] { return connected(link); })) << link.status().dump();
  EXPECT_EQ(link.status()["reconnects"], 1);
  EXPECT_EQ(link.status()["error"], "");
  EXPECT_TRUE(sim->output(kEnable));  // the outputs are driven as last asked
  EXPECT_TRUE(sim->output(kLamp));
  sim->edge(kIndex, t0 + 1s, true);
  const auto after = pop_edges(link, 1);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].seq, 2u);  // the link's count runs on
  EXPECT_EQ(after[0].time, t0 + 1s);
  EXPECT_EQ(link.status()["lost_edges"], 0);
  EXPECT_GE(rx.records(), 1u);  // gpio_rx logged the loss
}

TEST(GpioLinkHil, AMissingLineKeepsRetryingAndNamesTheLine) {
  const std::string name = unique_chip();
  auto sim = open_sim(name, {kIndex, kEnable});  // no lamp line
  daemon::GpioLink link(link_config(name));
  link.start();
  ASSERT_TRUE(wait_for([&] {
    return link.status()["error"].get<std::string>().find(kLamp) != std::string::npos;
  })) << link.status().dump();
  EXPECT_THAT(link.status()["error"].get<std::string>(), HasSubstr("lamp output"));
  ASSERT_TRUE(wait_for([&] { return link.status()["open_failures"].get<int>() >= 2; }));
  EXPECT_EQ(link.status()["state"], "connecting");
  // A failed attempt releases what it had requested (between attempts nothing is held).
  EXPECT_TRUE(wait_for([&] { return sim->holders(kEnable) == 0; }));
}

TEST(GpioLinkHil, WithoutALampLineSetLampSaysSo) {
  const std::string name = unique_chip();
  auto sim = open_sim(name, {kIndex, kEnable});
  auto cfg = link_config(name);
  cfg.lamp_line = "";
  daemon::GpioLink link(cfg);
  link.start();
  ASSERT_TRUE(wait_for([&] { return connected(link); })) << link.status().dump();
  auto r = link.set_lamp(true);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, core::ErrorCode::kInvalidArgument);
  EXPECT_THAT(r.error().message, HasSubstr("gpio.lamp_line is empty"));
  EXPECT_EQ(link.status()["lines"]["lamp"], nullptr);
}

TEST(GpioLinkHil, RxStepAllocatesNothing) {
  const std::string name = unique_chip();
  auto sim = open_sim(name);
  daemon::GpioLink link(link_config(name));
  daemon::RtLog log(64);
  link.start();
  ASSERT_TRUE(wait_for([&] { return connected(link); })) << link.status().dump();
  link.rx_step(daemon::mono_now(), log);  // the first step of a session, outside the count
  // The counter works on this thread:
  t_counting = true;
  auto* probe = new std::string(100, 'x');
  t_counting = false;
  delete probe;
  ASSERT_GE(t_allocations, 1);

  const core::MonoTime t0 = daemon::mono_now() - 1s;
  std::thread sender([&] {
    for (int i = 0; i < 50; ++i) sim->edge(kIndex, t0 + i * 1ms, true);
  });
  const long before = t_allocations;
  t_counting = true;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (link.ring().size_approx() < 50 && std::chrono::steady_clock::now() < deadline) {
    link.rx_step(daemon::mono_now(), log);
  }
  t_counting = false;
  sender.join();
  EXPECT_EQ(link.ring().size_approx(), 50u);
  EXPECT_EQ(t_allocations - before, 0);
}

}  // namespace
}  // namespace yawscan
