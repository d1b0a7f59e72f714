// yawscan-stream-load: many point-stream clients against one server at once (issue 7): clients
// that keep up, slow ones (a read rate limit and a small SO_RCVBUF: the server must drop for
// them), stalled ones (subscribe, never read) and churning ones (connect, read a little,
// disconnect, again). Reports each client's throughput, gaps and latency (telegram -> receipt),
// the aggregate rate and, with --pid, the server's fds, memory and CPU. docs/cli.md.
#include <poll.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "yawscan/drivers/clock.hpp"
#include "yawscan/drivers/stream/stream_client.hpp"
#include "yawscan/drivers/stream/stream_meter.hpp"

namespace {

using namespace yawscan;
namespace ws = drivers::stream;
using std::chrono::milliseconds;

struct Options {
  std::string stream = "127.0.0.1:5417";
  int clients = 1, slow = 0, stalled = 0, churn = 0;
  std::uint64_t churn_cycles = 1000;
  double slow_rate = 100e3;  // bytes/s
  int slow_rcvbuf = 4096;
  int rcvbuf = 0;
  std::string frame = "sensor";
  double duration_s = 10;
  int pid = 0;
  bool json = false;
};

volatile std::sig_atomic_t g_signal = 0;

// The run's end, for every thread: the deadline, SIGINT or SIGTERM.
class Stop {
 public:
  void set() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    flag_.store(true, std::memory_order_relaxed);
    cv_.notify_all();
  }
  bool is_set() const { return flag_.load(std::memory_order_relaxed) || g_signal != 0; }
  void wait_until(std::chrono::steady_clock::time_point until) {
    std::unique_lock lock(mutex_);
    cv_.wait_until(lock, until, [&] { return stop_; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::atomic<bool> flag_{false};
};

struct Report {
  std::string kind;
  int id = 0;
  double seconds = 0;
  std::uint64_t bytes = 0;
  ws::MeterCounts counts;
  core::LatencySummary latency;
  std::uint64_t cycles = 0, cycle_failures = 0;  // churn
  bool connected = false;                        // not churn: it got the hello and subscribed
  bool closed_by_server = false;                 // stalled: the server gave up on it
  std::string error;
};

double ms(core::Nanos d) { return std::chrono::duration<double, std::milli>(d).count(); }

ws::ClientOptions client_options(const Options& o, const ws::Endpoint& e, int rcvbuf) {
  ws::ClientOptions c;
  c.server = e;
  c.subscribe.frame = o.frame == "world" ? ws::Frame::kWorld : ws::Frame::kSensor;
  c.receive_buffer_bytes = rcvbuf;
  return c;
}

// A client that reads everything (rate 0) or at most `rate` bytes/s.
void run_reader(const ws::ClientOptions& co, double rate, Stop& stop, Report& r) {
  auto client = ws::StreamClient::connect(co);
  if (!client) {
    r.error = client.error().message;
    return;
  }
  r.connected = true;
  ws::StreamMeter meter;
  const core::MonoTime start = drivers::mono_now();
  const std::uint64_t bytes0 = client->bytes_received();
  while (!stop.is_set()) {
    auto m = client->next(milliseconds(100));
    if (!m) {
      r.error = m.error().message;
      break;
    }
    if (*m) meter.add(**m, drivers::mono_now());
    if (rate > 0) {  // pace: the bytes read so far may not be ahead of the rate
      const double ahead_s = static_cast<double>(client->bytes_received() - bytes0) / rate -
                             core::to_seconds(drivers::mono_now() - start);
      if (ahead_s > 0)
        std::this_thread::sleep_for(std::chrono::duration<double>(std::min(ahead_s, 0.1)));
    }
  }
  r.seconds = core::to_seconds(drivers::mono_now() - start);
  r.bytes = client->bytes_received() - bytes0;
  r.counts = meter.counts();
  r.latency = meter.latency();
  if (r.error.empty() && !meter.last_error().empty()) r.error = meter.last_error();
}

// Connects and subscribes, then never reads until the end.
void run_stalled(const ws::ClientOptions& co, Stop& stop,
                 const std::chrono::steady_clock::time_point end, Report& r) {
  auto client = ws::StreamClient::connect(co);
  if (!client) {
    r.error = client.error().message;
    return;
  }
  r.connected = true;
  const core::MonoTime start = drivers::mono_now();
  stop.wait_until(end);
  r.seconds = core::to_seconds(drivers::mono_now() - start);
  pollfd p{client->fd(), POLLRDHUP, 0};
  r.closed_by_server = ::poll(&p, 1, 0) == 1 && (p.revents & (POLLRDHUP | POLLHUP)) != 0;
}

// Connect, read up to the first points block (at most 200 ms), disconnect; until the shared
// cycle budget is spent or the run ends.
void run_churn(const ws::ClientOptions& co, std::atomic<std::uint64_t>& budget, Stop& stop,
               Report& r) {
  const core::MonoTime start = drivers::mono_now();
  while (!stop.is_set()) {
    std::uint64_t left = budget.load();
    while (left > 0 && !budget.compare_exchange_weak(left, left - 1)) {
    }
    if (left == 0) break;
    ++r.cycles;
    auto client = ws::StreamClient::connect(co);
    if (!client) {
      ++r.cycle_failures;
      r.error = client.error().message;
      continue;
    }
    const core::MonoTime until = drivers::mono_now() + milliseconds(200);
    for (core::MonoTime now = drivers::mono_now(); now < until; now = drivers::mono_now()) {
      auto m = client->next(std::chrono::ceil<milliseconds>(until - now));
      if (!m) {
        ++r.cycle_failures;
        r.error = m.error().message;
        break;
      }
      if (*m) ++r.counts.messages;
      if (*m && (*m)->type == ws::MsgType::kPoints) {
        ++r.counts.blocks;
        r.counts.points += std::get<ws::Points>((*m)->message).count();
        break;
      }
    }
    r.bytes += client->bytes_received();
  }
  r.seconds = core::to_seconds(drivers::mono_now() - start);
}

// ---- The server's process (/proc/PID).

struct ProcSample {
  bool ok = false;
  std::size_t fds = 0;
  std::uint64_t rss_kib = 0;
  std::uint64_t cpu_ticks = 0;  // utime + stime
};

ProcSample sample(int pid) {
  ProcSample s;
  if (pid <= 0) return s;
  const std::string dir = "/proc/" + std::to_string(pid);
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(dir + "/fd", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    ++s.fds;
  }
  std::ifstream status(dir + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) s.rss_kib = std::stoull(line.substr(6));
  }
  std::ifstream stat(dir + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const std::size_t paren = text.rfind(')');  // the name may hold spaces
  if (paren == std::string::npos) return s;
  std::istringstream fields(text.substr(paren + 2));
  std::string f;
  for (int i = 3; i <= 15 && fields >> f; ++i) {  // fields 14 and 15: utime, stime
    if (i == 14 || i == 15) s.cpu_ticks += std::stoull(f);
  }
  s.ok = !ec && s.rss_kib > 0;
  return s;
}

nlohmann::ordered_json to_json(const Report& r) {
  const double s = std::max(r.seconds, 1e-9);
  nlohmann::ordered_json j = {{"kind", r.kind},
                              {"id", r.id},
                              {"seconds", r.seconds},
                              {"points", r.counts.points},
                              {"points_per_s", static_cast<double>(r.counts.points) / s},
                              {"mb_per_s", static_cast<double>(r.bytes) / 1e6 / s},
                              {"messages", r.counts.messages},
                              {"blocks", r.counts.blocks},
                              {"gaps", r.counts.gaps()},
                              {"missed", r.counts.all_missed()},
                              {"latency_p50_ms", ms(r.latency.p50)},
                              {"latency_p99_ms", ms(r.latency.p99)},
                              {"latency_max_ms", ms(r.latency.max)}};
  if (r.kind == "churn") {
    j["cycles"] = r.cycles;
    j["cycle_failures"] = r.cycle_failures;
  }
  if (r.kind == "stalled") j["closed_by_server"] = r.closed_by_server;
  j["error"] = r.error;
  return j;
}

void print_report(const Report& r) {
  const double s = std::max(r.seconds, 1e-9);
  std::printf(
      "%-7s %3d %10.0f pts/s %7.2f MB/s %9llu msgs %5llu gaps %7llu missed  "
      "latency p50 %.3f p99 %.3f max %.3f ms",
      r.kind.c_str(), r.id, static_cast<double>(r.counts.points) / s,
      static_cast<double>(r.bytes) / 1e6 / s, static_cast<unsigned long long>(r.counts.messages),
      static_cast<unsigned long long>(r.counts.gaps()),
      static_cast<unsigned long long>(r.counts.all_missed()), ms(r.latency.p50), ms(r.latency.p99),
      ms(r.latency.max));
  if (r.kind == "churn") {
    std::printf("  cycles %llu (%llu failed)", static_cast<unsigned long long>(r.cycles),
                static_cast<unsigned long long>(r.cycle_failures));
  }
  if (r.kind == "stalled") std::printf("  closed by server: %s", r.closed_by_server ? "yes" : "no");
  if (!r.error.empty()) std::printf("  error: %s", r.error.c_str());
  std::printf("\n");
}

// The whole run: the server's process sampled before, during (RSS) and after.
struct Run {
  std::vector<Report> reports;
  double seconds = 0;
  ProcSample before, at_end, after;  // at_end: before the clients leave (for the CPU share)
  std::uint64_t rss_max_kib = 0;
};

void run_load(const Options& o, const ws::Endpoint& endpoint, Run& run) {
  const auto end = std::chrono::steady_clock::now() +
                   std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(o.duration_s));
  Stop stop;
  std::atomic<std::uint64_t> budget{o.churn > 0 ? o.churn_cycles : 0};
  for (const auto& [kind, n] : {std::pair{"normal", o.clients},
                                {"slow", o.slow},
                                {"stalled", o.stalled},
                                {"churn", o.churn}}) {
    for (int i = 0; i < n; ++i) {
      run.reports.emplace_back();
      run.reports.back().kind = kind;
      run.reports.back().id = i;
    }
  }
  std::vector<std::thread> threads;  // the reports stay where they are from here on
  const core::MonoTime t0 = drivers::mono_now();
  for (Report& r : run.reports) {
    if (r.kind == "normal") {
      threads.emplace_back(run_reader, client_options(o, endpoint, o.rcvbuf), 0.0, std::ref(stop),
                           std::ref(r));
    } else if (r.kind == "slow") {
      threads.emplace_back(run_reader, client_options(o, endpoint, o.slow_rcvbuf), o.slow_rate,
                           std::ref(stop), std::ref(r));
    } else if (r.kind == "stalled") {
      threads.emplace_back(run_stalled, client_options(o, endpoint, o.slow_rcvbuf), std::ref(stop),
                           end, std::ref(r));
    } else {
      threads.emplace_back(run_churn, client_options(o, endpoint, o.rcvbuf), std::ref(budget),
                           std::ref(stop), std::ref(r));
    }
  }
  run.rss_max_kib = run.before.rss_kib;
  while (std::chrono::steady_clock::now() < end && g_signal == 0) {
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
        milliseconds(100), end - std::chrono::steady_clock::now()));
    if (o.pid > 0) run.rss_max_kib = std::max(run.rss_max_kib, sample(o.pid).rss_kib);
  }
  run.at_end = sample(o.pid);
  run.seconds = core::to_seconds(drivers::mono_now() - t0);
  stop.set();
  for (auto& t : threads) t.join();
  // The server closes its side of each client a moment later: wait up to 2 s for the fds.
  run.after = sample(o.pid);
  const auto settle = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (o.pid > 0 && run.after.fds > run.before.fds && std::chrono::steady_clock::now() < settle) {
    std::this_thread::sleep_for(milliseconds(50));
    run.after = sample(o.pid);
  }
  run.rss_max_kib = std::max({run.rss_max_kib, run.at_end.rss_kib, run.after.rss_kib});
}

void print_run(const Options& o, const Run& run) {
  double total = 0, normal = 0;
  for (const Report& r : run.reports) {
    total += static_cast<double>(r.counts.points);
    if (r.kind == "normal") normal += static_cast<double>(r.counts.points);
  }
  const double s = std::max(run.seconds, 1e-9);
  const long tck = ::sysconf(_SC_CLK_TCK);
  const double cpu_share = o.pid > 0 && tck > 0
                               ? static_cast<double>(run.at_end.cpu_ticks - run.before.cpu_ticks) /
                                     static_cast<double>(tck) / s
                               : 0.0;
  const auto mib = [](std::uint64_t kib) { return static_cast<double>(kib) / 1024.0; };
  if (!o.json) {
    for (const Report& r : run.reports) print_report(r);
    std::printf("total: %.0f points/s over %.1f s (clients that keep up: %.0f points/s)\n",
                total / s, s, normal / s);
    if (o.pid > 0) {
      std::printf("server %d: fds %zu -> %zu, RSS %.1f -> %.1f MiB (max %.1f), CPU %.1f %%\n",
                  o.pid, run.before.fds, run.after.fds, mib(run.before.rss_kib),
                  mib(run.after.rss_kib), mib(run.rss_max_kib), 100.0 * cpu_share);
    }
    return;
  }
  nlohmann::ordered_json clients = nlohmann::ordered_json::array();
  for (const Report& r : run.reports) clients.push_back(to_json(r));
  nlohmann::ordered_json j = {{"stream", o.stream},
                              {"frame", o.frame},
                              {"seconds", run.seconds},
                              {"clients", clients},
                              {"total_points_per_s", total / s},
                              {"normal_points_per_s", normal / s}};
  if (o.pid > 0) {
    j["server"] = {{"pid", o.pid},
                   {"fds_before", run.before.fds},
                   {"fds_after", run.after.fds},
                   {"rss_kib_before", run.before.rss_kib},
                   {"rss_kib_after", run.after.rss_kib},
                   {"rss_kib_max", run.rss_max_kib},
                   {"cpu_share", cpu_share}};
  }
  std::printf("%s\n", j.dump(2).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"yawscan-stream-load: many point-stream clients against one server"};
  Options o;
  app.add_option("--stream", o.stream, "the server, HOST:PORT")->capture_default_str();
  app.add_option("--clients", o.clients, "clients that keep up")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--slow", o.slow, "clients that read at most --slow-rate")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--slow-rate", o.slow_rate, "bytes/s a slow client reads")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--slow-rcvbuf", o.slow_rcvbuf, "a slow client's SO_RCVBUF (bytes)")
      ->capture_default_str()
      ->check(CLI::Range(1024, 1 << 26));
  app.add_option("--rcvbuf", o.rcvbuf, "the other clients' SO_RCVBUF (0: the kernel's default)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1 << 28));
  app.add_option("--stalled", o.stalled, "clients that subscribe and never read")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--churn", o.churn, "threads that connect, read a little, disconnect, again")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  app.add_option("--churn-cycles", o.churn_cycles, "connect/disconnect cycles in all")
      ->capture_default_str();
  app.add_option("--frame", o.frame, "sensor or world")
      ->capture_default_str()
      ->check(CLI::IsMember({"sensor", "world"}));
  app.add_option("-d,--duration", o.duration_s, "seconds to run")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 86400.0));
  app.add_option("--pid", o.pid, "the server's process: its fds, RSS and CPU from /proc");
  app.add_flag("--json", o.json, "one JSON object");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  const auto endpoint = ws::parse_endpoint(o.stream);
  if (!endpoint) {
    std::fprintf(stderr, "yawscan-stream-load: --stream: %s\n", endpoint.error().message.c_str());
    return 2;
  }
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_signal = 1; };
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);

  Run run;
  run.before = sample(o.pid);
  if (o.pid > 0 && !run.before.ok) {
    std::fprintf(stderr,
                 "yawscan-stream-load: cannot read /proc/%d (no such process, or not yours)\n",
                 o.pid);
    return 1;
  }
  run_load(o, *endpoint, run);
  print_run(o, run);
  for (const Report& r : run.reports) {
    if (r.kind != "churn" && !r.connected) return 1;  // its line says why
  }
  return 0;
}
