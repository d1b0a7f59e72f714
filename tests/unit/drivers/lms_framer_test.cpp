// The byte-at-a-time framer: every split, garbage, ACK/NAK, STX inside data, bad checksums,
// over-long LEN, and a corruption model over a million telegrams.
#include "yawscan/drivers/lms/lms_framer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <random>
#include <vector>

#include "yawscan/drivers/lms/lms_messages.hpp"

namespace yawscan::drivers::lms {
namespace {

using Bytes = std::vector<std::uint8_t>;

struct Collected {
  std::vector<Bytes> telegrams;
  int acks = 0;
  int naks = 0;
};

Collected run(Framer& framer, const Bytes& bytes) {
  Collected c;
  framer.feed(bytes, [&](Framer::Event e, const Frame& f) {
    if (e == Framer::Event::kTelegram) c.telegrams.emplace_back(f.raw.begin(), f.raw.end());
    if (e == Framer::Event::kAckByte) ++c.acks;
    if (e == Framer::Event::kNakByte) ++c.naks;
  });
  return c;
}

Bytes scan_telegram(std::size_t n, std::uint16_t seed) {
  Bytes data(2 + 2 * n);
  const std::uint16_t count = encode_count({static_cast<std::uint16_t>(n), false, 0, Units::kMm});
  data[0] = static_cast<std::uint8_t>(count & 0xFF);
  data[1] = static_cast<std::uint8_t>(count >> 8);
  for (std::size_t i = 0; i < n; ++i) {
    // Values full of 02h bytes: STX inside data is the normal case.
    const auto v = static_cast<std::uint16_t>((seed + i * 0x0102) & 0x1FFF);
    data[2 + 2 * i] = static_cast<std::uint8_t>(v & 0xFF);
    data[3 + 2 * i] = static_cast<std::uint8_t>(v >> 8);
  }
  return encode_reply(kScanData, data, 0x10);
}

Bytes concat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

const Bytes kModeOk = {0x02, 0x80, 0x03, 0x00, 0xA0, 0x00, 0x10, 0x16, 0x0A};

TEST(Framer, DeliversOneTelegramWithItsParts) {
  Framer framer;
  Frame seen;
  int count = 0;
  framer.feed(kModeOk, [&](Framer::Event e, const Frame& f) {
    ASSERT_EQ(e, Framer::Event::kTelegram);
    seen = f;
    ++count;
    EXPECT_EQ(f.address, 0x80);
    EXPECT_EQ(f.command, 0xA0);
    ASSERT_EQ(f.reply_data().size(), 1u);
    EXPECT_EQ(f.reply_data()[0], 0x00);
    EXPECT_EQ(f.reply_status(), 0x10);
    EXPECT_EQ(f.raw.size(), kModeOk.size());
  });
  EXPECT_EQ(count, 1);
  EXPECT_EQ(framer.pending(), 0u);
}

TEST(Framer, EverySplitPositionGivesTheSameTelegrams) {
  const Bytes stream = concat({kModeOk, scan_telegram(181, 7), scan_telegram(401, 99)});
  for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
    Framer framer;
    Collected all =
        run(framer, Bytes(stream.begin(), stream.begin() + static_cast<std::ptrdiff_t>(cut)));
    Collected rest =
        run(framer, Bytes(stream.begin() + static_cast<std::ptrdiff_t>(cut), stream.end()));
    all.telegrams.insert(all.telegrams.end(), rest.telegrams.begin(), rest.telegrams.end());
    ASSERT_EQ(all.telegrams.size(), 3u) << "cut at " << cut;
    EXPECT_EQ(framer.counters().checksum_errors, 0u);
  }
}

TEST(Framer, ReportsAckAndNakBetweenTelegrams) {
  Framer framer;
  const Collected c = run(framer, concat({{kAck}, kModeOk, {kNak}, {kAck}}));
  EXPECT_EQ(c.acks, 2);
  EXPECT_EQ(c.naks, 1);
  EXPECT_EQ(c.telegrams.size(), 1u);
}

TEST(Framer, SkipsGarbageBeforeTheFirstTelegram) {
  Framer framer;
  const Collected c = run(framer, concat({{0xFF, 0x13, 0x80, 0x00, 0x55}, kModeOk}));
  ASSERT_EQ(c.telegrams.size(), 1u);
  EXPECT_EQ(c.telegrams[0], kModeOk);
  EXPECT_EQ(framer.counters().dropped_bytes, 5u);
}

TEST(Framer, StrayStxWithAPlausibleHeaderDoesNotSwallowTheRealTelegram) {
  // 02 80 20 00: a header claiming 32 bytes, then the real telegram starts inside it.
  Framer framer;
  const Bytes stream = concat({{0x02, 0x80, 0x20, 0x00}, kModeOk, scan_telegram(181, 3)});
  const Collected c = run(framer, stream);
  ASSERT_EQ(c.telegrams.size(), 2u);
  EXPECT_EQ(c.telegrams[0], kModeOk);
  EXPECT_EQ(framer.counters().checksum_errors, 1u);
}

TEST(Framer, ImpossibleHeadersResynchronise) {
  Framer framer;
  // Address below 80h from a device, LEN 0, LEN > 812.
  const Bytes stream =
      concat({{0x02, 0x00}, {0x02, 0x80, 0x00, 0x00}, {0x02, 0x80, 0x2D, 0x03}, kModeOk});
  const Collected c = run(framer, stream);
  ASSERT_EQ(c.telegrams.size(), 1u);
  EXPECT_EQ(framer.counters().bad_headers, 3u);
}

TEST(Framer, LenCapIs812) {
  Framer framer;
  const Bytes biggest = scan_telegram(401, 1);  // LEN 806
  EXPECT_EQ(run(framer, biggest).telegrams.size(), 1u);
  Bytes header = {0x02, 0x80, 0x2D, 0x03};  // 813
  run(framer, header);
  EXPECT_EQ(framer.counters().bad_headers, 1u);
  EXPECT_EQ(framer.pending(), 0u);
}

TEST(Framer, BadChecksumIsCountedAndTheNextTelegramStillArrives) {
  Bytes broken = kModeOk;
  broken[5] ^= 0x01;
  Framer framer;
  const Collected c = run(framer, concat({broken, kModeOk}));
  ASSERT_EQ(c.telegrams.size(), 1u);
  EXPECT_EQ(framer.counters().checksum_errors, 1u);
}

TEST(Framer, HostSideAcceptsRequestsOnly) {
  Framer host_side(FrameSource::kHost);
  const Collected c =
      run(host_side, concat({request_status(), kModeOk, request_variant({100, 25})}));
  EXPECT_EQ(c.telegrams.size(), 2u);
}

// A corruption model: each telegram is sent intact or with one fault (bit flip, dropped byte,
// inserted 02h, truncation). Every intact telegram must come out, once and in order, and
// nothing may come out that was not sent. ("Restored": a damaged telegram whose bytes came out
// exactly as sent, e.g. one missing its last checksum byte 02h, completed by the next STX.)
TEST(Framer, CorruptionModelNeverAcceptsDamageAndRecoversEveryIntactTelegram) {
  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> fault(0,
                                           9);  // 0-5 intact, 6 flip, 7 drop, 8 insert, 9 truncate
  std::uniform_int_distribution<int> size(1, 40);
  constexpr int kTelegrams = 1'000'000;
  Framer framer;
  std::deque<Bytes> expected;  // intact telegrams sent and not yet delivered
  std::size_t intact = 0, delivered = 0, false_accepts = 0, missed = 0, restored = 0;
  std::deque<Bytes> recent;  // the last originals sent, intact or not
  auto sink = [&](Framer::Event e, const Frame& f) {
    if (e != Framer::Event::kTelegram) return;
    ++delivered;
    const Bytes got(f.raw.begin(), f.raw.end());
    auto it = std::find(expected.begin(), expected.end(), got);
    if (it == expected.end()) {
      if (std::find(recent.begin(), recent.end(), got) != recent.end()) {
        ++restored;  // byte-identical to a telegram that was sent: its damage was only framing
        return;
      }
      if (++false_accepts <= 5) {
        std::string h;
        for (auto b : got) h += " " + std::to_string(b);
        std::printf("false accept:%s\n", h.c_str());
      }
      return;
    }
    missed += static_cast<std::size_t>(it - expected.begin());
    expected.erase(expected.begin(), it + 1);
  };
  for (int i = 0; i < kTelegrams; ++i) {
    const Bytes original =
        scan_telegram(static_cast<std::size_t>(size(rng)), static_cast<std::uint16_t>(rng()));
    Bytes t = original;
    recent.push_back(original);
    if (recent.size() > 64) recent.pop_front();
    std::uniform_int_distribution<std::size_t> pos(0, t.size() - 1);
    switch (fault(rng)) {
      case 6:
        t[pos(rng)] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
        break;
      case 7:
        t.erase(t.begin() + static_cast<std::ptrdiff_t>(pos(rng)));
        break;
      case 8:
        t.insert(t.begin() + static_cast<std::ptrdiff_t>(pos(rng) + 1), kStx);
        break;
      case 9:
        t.resize(pos(rng) + 1);
        break;
      default:
        break;
    }
    // Intact means the whole original telegram is still there, unchanged and contiguous (an 02h
    // inserted right after the STX or after the last byte is a stray byte beside it; a
    // "truncation" at its last byte leaves it whole).
    if (std::search(t.begin(), t.end(), original.begin(), original.end()) != t.end()) {
      expected.push_back(original);
      ++intact;
    }
    framer.feed(t, sink);
  }
  // Intact telegrams at the end, then an idle line, resolve what the last fault left pending.
  for (int k = 0; k < 3; ++k) {
    const Bytes last = scan_telegram(3, static_cast<std::uint16_t>(k));
    expected.push_back(last);
    ++intact;
    framer.feed(last, sink);
  }
  framer.feed(Bytes(kMaxTelegram, 0x00), sink);  // line idle: completes any pending candidate
  missed += expected.size();
  std::printf(
      "corruption model: %zu telegrams, %zu intact, %zu delivered (%zu restored), %zu false "
      "accepts, %llu checksum errors, %llu bad headers, %llu bytes dropped\n",
      static_cast<std::size_t>(kTelegrams), intact, delivered, restored, false_accepts,
      static_cast<unsigned long long>(framer.counters().checksum_errors),
      static_cast<unsigned long long>(framer.counters().bad_headers),
      static_cast<unsigned long long>(framer.counters().dropped_bytes));
  EXPECT_EQ(false_accepts, 0u);
  EXPECT_EQ(missed, 0u);
  EXPECT_EQ(delivered, intact + restored);
}

}  // namespace
}  // namespace yawscan::drivers::lms
