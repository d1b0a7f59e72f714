// The user-space GPIO chip's message codec: every message round-trips, and truncated, padded,
// out-of-range or mutated bytes are refused rather than misread.
#include "yawscan/drivers/gpio/gpio_messages.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <string>
#include <vector>

namespace yawscan::drivers::gpio {
namespace {

std::vector<std::uint8_t> bytes_of(const Message& m) {
  std::array<std::uint8_t, kMaxMessage> buf{};
  const std::size_t n = encode(m, buf);
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)};
}

std::vector<Message> samples() {
  return {
      Hello{kProtocolVersion, "yawscand"},
      Hello{kProtocolVersion, ""},
      ChipInfo{kProtocolVersion, 3, "sim"},
      RequestEdges{7, EdgeSelect::kFalling, "SCANDRIVE_INDEX"},
      RequestEdges{0, EdgeSelect::kBoth, "x"},
      RequestOutput{1, true, "SCANDRIVE_ENABLE"},
      RequestOk{0xDEADBEEF, 2},
      RequestError{3, RequestErrorCode::kBusy, "busy on chip 'sim'"},
      EdgeEvent{2, false, 0x0102030405060708ULL, 123456789012345LL},
      SetOutput{9, true},
  };
}

TEST(GpioMessages, EveryMessageRoundTrips) {
  for (const auto& m : samples()) {
    const auto b = bytes_of(m);
    ASSERT_FALSE(b.empty()) << m.index();
    const auto d = decode(b);
    ASSERT_TRUE(d.has_value()) << m.index();
    EXPECT_EQ(bytes_of(*d), b) << m.index();
    EXPECT_EQ(d->index(), m.index());
  }
}

TEST(GpioMessages, EdgeEventFieldsAreLittleEndianAtTheDocumentedOffsets) {
  const auto b = bytes_of(EdgeEvent{0x11223344, false, 5, 0x0A0B0C0D0E0F1011LL});
  ASSERT_EQ(b.size(), 24u);
  EXPECT_EQ(b[0], 0x07);
  EXPECT_EQ(b[1], 1);  // falling
  EXPECT_EQ(b[4], 0x44);
  EXPECT_EQ(b[7], 0x11);
  EXPECT_EQ(b[8], 5);
  EXPECT_EQ(b[16], 0x11);
  EXPECT_EQ(b[23], 0x0A);
  EdgeEvent e;
  ASSERT_TRUE(decode_edge(b, e));
  EXPECT_EQ(e.handle, 0x11223344u);
  EXPECT_FALSE(e.rising);
  EXPECT_EQ(e.seq, 5u);
  EXPECT_EQ(e.ts_ns, 0x0A0B0C0D0E0F1011LL);
}

TEST(GpioMessages, EveryTruncationAndEveryExtraByteIsRefused) {
  for (const auto& m : samples()) {
    auto b = bytes_of(m);
    for (std::size_t len = 0; len < b.size(); ++len) {
      EXPECT_FALSE(decode(std::span(b).first(len)).has_value())
          << "message " << m.index() << " cut to " << len;
    }
    b.push_back(0);
    EXPECT_FALSE(decode(b).has_value()) << "message " << m.index() << " with a byte more";
  }
}

TEST(GpioMessages, UnknownTypesEnumsAndReservedBytesAreRefused) {
  auto edge = bytes_of(EdgeEvent{1, true, 1, 1});
  auto bad = edge;
  bad[0] = 0x09;
  EXPECT_FALSE(decode(bad).has_value());
  bad = edge;
  bad[1] = 2;  // neither rising nor falling
  EXPECT_FALSE(decode(bad).has_value());
  bad = edge;
  bad[2] = 1;  // reserved
  EXPECT_FALSE(decode(bad).has_value());
  bad = edge;
  bad[23] = 0x80;  // a negative time
  EXPECT_FALSE(decode(bad).has_value());

  auto req = bytes_of(RequestEdges{1, EdgeSelect::kRising, "L"});
  req[1] = 3;
  EXPECT_FALSE(decode(req).has_value());
  auto out = bytes_of(RequestOutput{1, false, "L"});
  out[1] = 2;  // not a boolean
  EXPECT_FALSE(decode(out).has_value());
  auto err = bytes_of(RequestError{1, RequestErrorCode::kUnknownLine, ""});
  err[1] = 0;
  EXPECT_FALSE(decode(err).has_value());
}

TEST(GpioMessages, NamesMustBePrintableAndWithinBounds) {
  EXPECT_EQ(bytes_of(RequestEdges{1, EdgeSelect::kRising, ""}).size(), 0u);
  EXPECT_EQ(bytes_of(RequestEdges{1, EdgeSelect::kRising, std::string(64, 'a')}).size(), 0u);
  EXPECT_EQ(bytes_of(RequestEdges{1, EdgeSelect::kRising, std::string(63, 'a')}).size(), 72u);
  EXPECT_EQ(bytes_of(RequestOutput{1, false, "tab\there"}).size(), 0u);
  EXPECT_EQ(bytes_of(ChipInfo{1, 0, ""}).size(), 0u);
  EXPECT_EQ(bytes_of(RequestError{1, RequestErrorCode::kBusy, std::string(121, 'e')}).size(), 0u);

  auto b = bytes_of(RequestOutput{1, false, "LINE"});
  b[9] = 0x01;  // a control character inside the name
  EXPECT_FALSE(decode(b).has_value());
}

TEST(GpioMessages, EncodeRefusesABufferTooSmall) {
  std::array<std::uint8_t, 23> small{};
  EXPECT_EQ(encode(EdgeEvent{1, true, 1, 1}, small), 0u);
  std::array<std::uint8_t, 9> tiny{};
  EXPECT_EQ(encode(RequestEdges{1, EdgeSelect::kRising, "AB"}, tiny), 0u);
}

TEST(GpioMessages, DecodeEdgeRefusesOtherMessages) {
  EdgeEvent e;
  EXPECT_FALSE(decode_edge(bytes_of(SetOutput{1, true}), e));
  EXPECT_FALSE(decode_edge(bytes_of(RequestOk{1, 2}), e));
}

TEST(GpioMessages, MutatedMessagesDecodeOnlyToCanonicalMessages) {
  const auto base = samples();
  std::mt19937 rng(7);
  std::size_t decoded = 0;
  std::size_t refused = 0;
  for (int i = 0; i < 100000; ++i) {
    auto b = bytes_of(base[rng() % base.size()]);
    for (auto k = rng() % 3 + 1; k > 0; --k) {
      const auto what = rng() % 4;
      if (what == 0 && !b.empty()) {
        b.resize(rng() % b.size());
      } else if (what == 1) {
        b.push_back(static_cast<std::uint8_t>(rng()));
      } else if (!b.empty()) {
        b[rng() % b.size()] = static_cast<std::uint8_t>(what == 2 ? rng() % 4 : rng());
      }
    }
    const auto m = decode(b);
    if (!m) {
      ++refused;
      continue;
    }
    ++decoded;
    EXPECT_EQ(bytes_of(*m), b);  // whatever decodes encodes back to the very same bytes
  }
  EXPECT_GT(decoded, 1000u);  // both outcomes are reached: the test can fail either way
  EXPECT_GT(refused, 1000u);
}

}  // namespace
}  // namespace yawscan::drivers::gpio
