// The simulator's user-space GPIO chip: named lines served on "yawscan/gpio/<chip>" (protocol in
// drivers/gpio/gpio_messages.hpp). Hosts request inputs with edge events and outputs by name; the
// simulation calls edge() (the drive, once per revolution for the index pulse) and reads the
// outputs a host drives. Like gpiolib, an output keeps its value when its holder goes away.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "yawscan/core/error.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/drivers/gpio/gpio_messages.hpp"
#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::sim {

class SimGpioChip {
 public:
  struct Counters {
    std::size_t peers = 0;             // connected hosts now
    std::uint64_t sessions = 0;        // hosts that said Hello
    std::uint64_t requests = 0;        // line requests granted
    std::uint64_t refused = 0;         // line requests refused
    std::uint64_t edges = 0;           // edge() calls on a known line
    std::uint64_t events_sent = 0;     // edge events delivered to hosts
    std::uint64_t events_dropped = 0;  // a host's socket was full (its sequence shows the gap)
    std::uint64_t events_lost = 0;     // withheld by lose_next_edges()
    std::uint64_t output_sets = 0;
    std::uint64_t bad_messages = 0;  // undecodable, or not allowed in the session's state
  };

  // Listens at once (a second chip of the same name in any process fails here).
  static core::Expected<std::unique_ptr<SimGpioChip>> open(std::string chip_name,
                                                           std::vector<std::string> line_names);
  ~SimGpioChip();  // stop(), and the address is free again

  void start();  // the thread that serves hosts
  void stop();   // hosts see the chip vanish (hang-up); the listener closes too

  // Thread-safe. An edge on `line` at `at`, sent to every host that requested edge events of
  // that kind on it. Unknown lines are ignored.
  void edge(const std::string& line, core::MonoTime at, bool rising);
  // Fault: the next `count` edges on `line` are counted in every request's sequence but not sent.
  void lose_next_edges(const std::string& line, unsigned count);

  bool output(const std::string& line) const;  // the value a host drove (false if never)
  // Hosts holding `line` (as output or for edge events) now.
  std::size_t holders(const std::string& line) const;
  Counters counters() const;
  const std::string& name() const { return name_; }
  std::string address() const;

 private:
  struct Request {
    drivers::gpio::LineHandle handle = 0;
    std::size_t line = 0;
    bool output = false;
    drivers::gpio::EdgeSelect edge = drivers::gpio::EdgeSelect::kRising;
    std::uint64_t seq = 0;
  };
  struct Peer {
    drivers::UniqueFd fd;
    bool hello = false;
    bool dead = false;
    std::string consumer;
    std::vector<Request> requests;
  };
  struct Line {
    std::string name;
    bool value = false;
    unsigned lose_next = 0;
  };

  SimGpioChip(std::string name, std::vector<std::string> lines, drivers::UniqueFd listener);
  void run();
  void handle(Peer& peer, std::span<const std::uint8_t> bytes);  // under mutex_
  void reply(Peer& peer, const drivers::gpio::Message& m);       // under mutex_
  void refuse(Peer& peer, drivers::gpio::LineHandle h, drivers::gpio::RequestErrorCode code,
              const std::string& text);
  const Line* find(const std::string& name) const;
  Line* find(const std::string& name);
  void close_all();

  std::string name_;
  drivers::UniqueFd listener_;
  mutable std::mutex mutex_;  // lines_, peers_, counters_: the server thread vs. edge()/readers
  std::vector<Line> lines_;
  std::vector<std::unique_ptr<Peer>> peers_;
  Counters counters_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::sim
