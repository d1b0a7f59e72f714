// The point stream's codec (docs/protocols.md "Point stream"): every message round-trips, the
// byte layout is the documented little-endian one, anything not canonical is refused, and the
// framer cuts any byte stream into the same messages or refuses a broken one.
#include "yawscan/drivers/stream/stream_messages.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace yawscan::drivers::stream {
namespace {

using Bytes = std::vector<std::uint8_t>;

template <class M>
Bytes bytes_of(const M& m) {
  Bytes b;
  encode(b, m);
  return b;
}

Bytes marker_bytes(MsgType type, const ScanMarker& m) {
  Bytes b;
  encode(b, type, m);
  return b;
}

PointsHeader sample_header() {
  PointsHeader h;
  h.seq = 0x0102030405060708ULL;
  h.base_time_ns = 1000;
  h.received_ns = -1;
  h.scan = 7;
  h.line = 9;
  h.frame = Frame::kWorld;
  h.decimation = 2;
  return h;
}

Bytes points_bytes(const PointsHeader& h, const std::vector<WirePoint>& points) {
  Bytes b;
  PointsWriter w(b);
  w.begin(h);
  for (const auto& p : points) w.add(p);
  w.finish();
  return b;
}

// Encodes a decoded message again, the points through PointsWriter one by one.
Bytes reencode(const Decoded& d) {
  Bytes b;
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, Points>) {
          PointsWriter w(b);
          w.begin(m.header);
          for (std::size_t i = 0; i < m.count(); ++i) w.add(m.point(i));
          w.finish();
        } else if constexpr (std::is_same_v<T, ScanMarker>) {
          encode(b, d.type, m);
        } else {
          encode(b, m);
        }
      },
      d.message);
  return b;
}

std::vector<Bytes> samples() {
  ScanMarker marker{42, -5, 3, 1234, {0.5, -0.5, 0.5, -0.5, 1.25, -2.5, 1e-9}};
  Status status{99, 1u << 20, 3, 1000, 7, 12, 256, 16};
  const std::string description = R"({"daemon":"0.1.0","frames":["sensor","world"]})";
  return {
      bytes_of(Hello{kVersionMajor, kVersionMinor, 123456789, kMaxBlockPoints, description}),
      bytes_of(Hello{2, 7, -1, 0, ""}),
      bytes_of(Subscribe{}),
      bytes_of(Subscribe{1, Frame::kWorld, 0, kMaxDecimation}),
      points_bytes(sample_header(), {}),
      points_bytes(sample_header(), {{0, 1.0f, 2.0f, 3.0f, 0.5f}, {4000000000u, -1, -2, -3, 1}}),
      marker_bytes(MsgType::kScanStart, marker),
      marker_bytes(MsgType::kScanEnd, marker),
      bytes_of(Gap{10, 5, 17}),
      bytes_of(status),
      bytes_of(ErrorMsg{ErrorCode::kTooManyClients, "too many clients (16)"}),
      bytes_of(ErrorMsg{ErrorCode::kIdle, ""}),
  };
}

Bytes with_u32(Bytes b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b.at(at + i) = static_cast<std::uint8_t>(v >> (8 * i));
  return b;
}

// Appends a byte and fixes the size field: a longer message of the same type.
Bytes padded(Bytes b) {
  b.push_back(0);
  return with_u32(b, 0, static_cast<std::uint32_t>(b.size()));
}

TEST(StreamMessages, EveryMessageRoundTripsByteIdentical) {
  for (const auto& b : samples()) {
    const auto d = decode(b);
    ASSERT_TRUE(d.has_value()) << d.error().message;
    EXPECT_EQ(reencode(*d), b) << to_string(d->type);
  }
}

TEST(StreamMessages, DecodedFieldsEqualTheEncodedOnes) {
  const std::string description = R"({"sensor":{"model":"LMS291"}})";
  const Bytes hb = bytes_of(Hello{1, 3, -42, 3000, description});  // decode() views its bytes
  auto hello = decode(hb);
  ASSERT_TRUE(hello);
  const auto& h = std::get<Hello>(hello->message);
  EXPECT_EQ(hello->type, MsgType::kHello);
  EXPECT_EQ(h.version_minor, 3);
  EXPECT_EQ(h.server_time_ns, -42);
  EXPECT_EQ(h.max_block_points, 3000u);
  EXPECT_EQ(h.description, description);

  auto sub = decode(bytes_of(Subscribe{1, Frame::kWorld, kWantStatus, 10}));
  ASSERT_TRUE(sub);
  const auto& s = std::get<Subscribe>(sub->message);
  EXPECT_EQ(s.frame, Frame::kWorld);
  EXPECT_EQ(s.flags, kWantStatus);
  EXPECT_EQ(s.decimation, 10);

  const auto pb = points_bytes(sample_header(), {{7, 1.5f, -0.25f, 3.0f, 0.75f}, {9, 0, 0, 0, 0}});
  auto pts = decode(pb);
  ASSERT_TRUE(pts);
  const auto& p = std::get<Points>(pts->message);
  EXPECT_EQ(p.header.seq, sample_header().seq);
  EXPECT_EQ(p.header.received_ns, -1);
  EXPECT_EQ(p.header.scan, 7u);
  EXPECT_EQ(p.header.line, 9u);
  EXPECT_EQ(p.header.frame, Frame::kWorld);
  EXPECT_EQ(p.header.decimation, 2);
  ASSERT_EQ(p.count(), 2u);
  EXPECT_EQ(p.point(0).dt_ns, 7u);
  EXPECT_EQ(p.point(0).a, 1.5f);
  EXPECT_EQ(p.point(0).b, -0.25f);
  EXPECT_EQ(p.point(0).c, 3.0f);
  EXPECT_EQ(p.point(0).intensity, 0.75f);
  EXPECT_EQ(p.point(1).dt_ns, 9u);

  auto end = decode(marker_bytes(MsgType::kScanEnd, {5, 6, 7, 8, {0, 1, 0, 0, -1, -2, -3}}));
  ASSERT_TRUE(end);
  EXPECT_EQ(end->type, MsgType::kScanEnd);
  const auto& m = std::get<ScanMarker>(end->message);
  EXPECT_EQ(m.seq, 5u);
  EXPECT_EQ(m.time_ns, 6);
  EXPECT_EQ(m.scan, 7u);
  EXPECT_EQ(m.points, 8u);
  EXPECT_EQ(m.pose.qx, 1.0);
  EXPECT_EQ(m.pose.tz, -3.0);

  auto gap = decode(bytes_of(Gap{1, 2, 3}));
  ASSERT_TRUE(gap);
  EXPECT_EQ(std::get<Gap>(gap->message).total_missed, 3u);

  auto status = decode(bytes_of(Status{1, 2, 3, 4, 5, 6, 7, 8}));
  ASSERT_TRUE(status);
  const auto& st = std::get<Status>(status->message);
  EXPECT_EQ(st.ring_dropped, 3u);
  EXPECT_EQ(st.queued, 6u);
  EXPECT_EQ(st.clients, 8u);

  const Bytes eb = bytes_of(ErrorMsg{ErrorCode::kShuttingDown, "bye"});
  auto err = decode(eb);
  ASSERT_TRUE(err);
  EXPECT_EQ(std::get<ErrorMsg>(err->message).code, ErrorCode::kShuttingDown);
  EXPECT_EQ(std::get<ErrorMsg>(err->message).text, "bye");
}

TEST(StreamMessages, SubscribeIsTheDocumentedSixteenBytes) {
  const Bytes expected = {0x10, 0, 0, 0,  // size 16
                          0x02, 0,        // type: subscribe
                          0,    0,        // flags
                          0x01, 0,        // version major 1
                          0x01,           // frame: world
                          0x03,           // markers | status
                          0x05, 0,        // decimation 5
                          0,    0};       // reserved
  EXPECT_EQ(bytes_of(Subscribe{1, Frame::kWorld, kWantMarkers | kWantStatus, 5}), expected);
}

TEST(StreamMessages, PointsBlockIsTheDocumentedLittleEndianLayout) {
  const Bytes expected = {
      68,   0,    0,    0,    0x03, 0,    0,    0,     // size 68, type points, flags
      0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01,  // seq
      0xE8, 0x03, 0,    0,    0,    0,    0,    0,     // base_time_ns 1000
      0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,  // received_ns -1
      7,    0,    0,    0,    9,    0,    0,    0,     // scan 7, line 9
      1,    0,    2,    0,    1,    0,    0,    0,  // frame world, reserved, decimation 2, count 1
      0xF4, 0x01, 0,    0,                          // dt_ns 500
      0,    0,    0x80, 0x3F,                       // 1.0f
      0,    0,    0,    0xC0,                       // -2.0f
      0,    0,    0,    0x3F,                       // 0.5f
      0,    0,    0x80, 0x3E};                      // intensity 0.25f
  EXPECT_EQ(points_bytes(sample_header(), {{500, 1.0f, -2.0f, 0.5f, 0.25f}}), expected);
  EXPECT_EQ(kHeaderSize + kPointsHeaderSize + kPointSize, expected.size());
}

TEST(StreamMessages, EveryTruncationAndEveryExtraByteIsRefused) {
  for (const auto& b : samples()) {
    for (std::size_t len = 0; len < b.size(); ++len) {
      // The span cut short, and the size field made to agree with it.
      EXPECT_FALSE(decode(std::span(b).first(len))) << "cut to " << len;
      if (len >= kHeaderSize) {
        const Bytes cut = with_u32(Bytes(b.begin(), b.begin() + static_cast<long>(len)), 0,
                                   static_cast<std::uint32_t>(len));
        EXPECT_FALSE(decode(cut)) << "cut to " << len << " with its size field";
      }
    }
    EXPECT_FALSE(decode(padded(b))) << "with a byte more";
  }
}

TEST(StreamMessages, SizeFieldDisagreeingWithTheLengthIsRefused) {
  const auto b = bytes_of(Gap{1, 2, 3});
  const auto d = decode(with_u32(b, 0, static_cast<std::uint32_t>(b.size() + 1)));
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, core::ErrorCode::kParse);
  EXPECT_NE(d.error().message.find("size"), std::string::npos);
}

TEST(StreamMessages, MessagesLongerThanTheLimitAreRefused) {
  Bytes b = bytes_of(ErrorMsg{ErrorCode::kBadMessage, ""});
  b.resize(kMaxMessage + 1, 'x');
  EXPECT_FALSE(decode(with_u32(b, 0, static_cast<std::uint32_t>(b.size()))));
}

TEST(StreamMessages, NonZeroHeaderFlagsAreRefused) {
  for (const auto& b : samples()) {
    for (const std::size_t at : {std::size_t{6}, std::size_t{7}}) {
      Bytes bad = b;
      bad[at] = 1;
      EXPECT_FALSE(decode(bad)) << "flag byte " << at;
    }
  }
}

TEST(StreamMessages, UnknownTypesAreRefusedNamingTheType) {
  for (const int type : {0, 9, 255}) {
    Bytes b = bytes_of(Gap{});
    b[4] = static_cast<std::uint8_t>(type);
    const auto d = decode(b);
    ASSERT_FALSE(d);
    EXPECT_NE(d.error().message.find("type " + std::to_string(type)), std::string::npos);
  }
}

TEST(StreamMessages, UnknownFramesAreRefused) {
  Bytes sub = bytes_of(Subscribe{});
  sub[10] = 2;
  EXPECT_FALSE(decode(sub));
  Bytes pts = points_bytes(sample_header(), {});
  pts[8 + 32] = 2;
  EXPECT_FALSE(decode(pts));
  pts[8 + 32] = 1;
  pts[8 + 33] = 1;  // the reserved byte after the frame
  EXPECT_FALSE(decode(pts));
}

TEST(StreamMessages, DecimationOutsideOneToThousandIsRefused) {
  for (const int n : {0, 1001, 65535}) {
    const auto d = static_cast<std::uint16_t>(n);
    EXPECT_FALSE(decode(bytes_of(Subscribe{1, Frame::kSensor, kWantMarkers, d}))) << d;
    PointsHeader h = sample_header();
    h.decimation = d;
    EXPECT_FALSE(decode(points_bytes(h, {}))) << d;
  }
  EXPECT_TRUE(decode(bytes_of(Subscribe{1, Frame::kSensor, kWantMarkers, 1})));
  EXPECT_TRUE(decode(bytes_of(Subscribe{1, Frame::kSensor, kWantMarkers, 1000})));
}

TEST(StreamMessages, UnknownSubscribeFlagsAndReservedBitsAreRefused) {
  for (const int f : {0x04, 0x80, 0xFF}) {
    const auto flags = static_cast<std::uint8_t>(f);
    EXPECT_FALSE(decode(bytes_of(Subscribe{1, Frame::kSensor, flags, 1}))) << f;
  }
  Bytes b = bytes_of(Subscribe{});
  b[14] = 1;
  EXPECT_FALSE(decode(b));
  EXPECT_TRUE(decode(bytes_of(Subscribe{1, Frame::kSensor, 0, 1})));
}

TEST(StreamMessages, PointCountDisagreeingWithTheBodyIsRefused) {
  const Bytes one = points_bytes(sample_header(), {{1, 1, 1, 1, 1}});
  const std::size_t count_at = kHeaderSize + kPointsHeaderSize - 4;
  EXPECT_FALSE(decode(with_u32(one, count_at, 2)));
  EXPECT_FALSE(decode(with_u32(one, count_at, 0)));
  Bytes extra = one;  // a partial point after the last one
  for (int i = 0; i < 10; ++i) extra.push_back(0);
  EXPECT_FALSE(decode(with_u32(extra, 0, static_cast<std::uint32_t>(extra.size()))));
}

TEST(StreamMessages, MalformedHelloStatusAndErrorAreRefused) {
  Bytes hello = bytes_of(Hello{1, 0, 0, 0, "{}"});
  hello[8] ^= 1;  // the magic
  EXPECT_FALSE(decode(hello));
  hello = bytes_of(Hello{1, 0, 0, 0, "{}"});
  EXPECT_FALSE(decode(with_u32(hello, 28, 3)));  // description length
  Bytes status = bytes_of(Status{});
  status.back() = 1;  // reserved
  EXPECT_FALSE(decode(status));
  Bytes error = bytes_of(ErrorMsg{ErrorCode::kIdle, "idle"});
  error.back() = '\n';
  EXPECT_FALSE(decode(error));
}

TEST(StreamMessages, EncodersKeepTextsWithinTheirLimits) {
  const std::string long_text(kMaxErrorText + 50, 'a');
  const Bytes eb = bytes_of(ErrorMsg{ErrorCode::kBadMessage, long_text});  // decode() views it
  auto e = decode(eb);
  ASSERT_TRUE(e);
  EXPECT_EQ(std::get<ErrorMsg>(e->message).text.size(), kMaxErrorText);
  const Bytes cb = bytes_of(ErrorMsg{ErrorCode::kBadMessage, "a\tb"});
  auto ctl = decode(cb);
  ASSERT_TRUE(ctl);
  EXPECT_EQ(std::get<ErrorMsg>(ctl->message).text, "a?b");
  const std::string long_json(kMaxDescription + 1, ' ');
  const Bytes hb = bytes_of(Hello{1, 0, 0, 0, long_json});
  auto h = decode(hb);
  ASSERT_TRUE(h);
  EXPECT_EQ(std::get<Hello>(h->message).description.size(), kMaxDescription);
}

TEST(PointsWriter, FillsToTheBlockLimitAndIgnoresMore) {
  Bytes b;
  PointsWriter w(b);
  w.begin(sample_header());
  for (std::size_t i = 0; i < kMaxBlockPoints; ++i) {
    EXPECT_FALSE(w.full());
    w.add({static_cast<std::uint32_t>(i), 1, 2, 3, 4});
  }
  EXPECT_TRUE(w.full());
  w.add({1, 1, 1, 1, 1});
  EXPECT_EQ(w.count(), kMaxBlockPoints);
  w.finish();
  EXPECT_LE(b.size(), kMaxMessage);
  auto d = decode(b);
  ASSERT_TRUE(d) << d.error().message;
  const auto& p = std::get<Points>(d->message);
  ASSERT_EQ(p.count(), kMaxBlockPoints);
  EXPECT_EQ(p.point(kMaxBlockPoints - 1).dt_ns, kMaxBlockPoints - 1);
}

TEST(PointsWriter, AppendsAfterWhatIsAlreadyInTheBuffer) {
  Bytes b = bytes_of(Gap{1, 2, 3});
  const std::size_t gap_size = b.size();
  PointsWriter w(b);
  w.begin(sample_header());
  w.add({1, 1, 1, 1, 1});
  w.finish();
  EXPECT_TRUE(decode(std::span(b).first(gap_size)));
  auto d = decode(std::span(b).subspan(gap_size));
  ASSERT_TRUE(d);
  EXPECT_EQ(std::get<Points>(d->message).count(), 1u);
}

Bytes stream_of_samples() {
  Bytes all;
  for (const auto& b : samples()) all.insert(all.end(), b.begin(), b.end());
  return all;
}

TEST(MessageFramer, CutsAStreamFedByteByByteIntoItsMessages) {
  const Bytes all = stream_of_samples();
  MessageFramer f;
  std::vector<Bytes> out;
  for (const std::uint8_t byte : all) {
    f.feed(std::span(&byte, 1));
    for (;;) {
      auto m = f.next();
      ASSERT_TRUE(m) << m.error().message;
      if (m->empty()) break;
      out.emplace_back(m->begin(), m->end());
    }
  }
  EXPECT_EQ(out, samples());
  EXPECT_EQ(f.buffered(), 0u);
}

TEST(MessageFramer, CutsAStreamFedInOneChunkIntoItsMessages) {
  const Bytes all = stream_of_samples();
  MessageFramer f;
  f.feed(all);
  std::vector<Bytes> out;
  for (auto m = f.next(); m && !m->empty(); m = f.next()) out.emplace_back(m->begin(), m->end());
  EXPECT_EQ(out, samples());
}

TEST(MessageFramer, KeepsMessagesWholeAcrossManyLargeFeeds) {
  Bytes block;
  PointsWriter w(block);
  w.begin(sample_header());
  for (std::size_t i = 0; i < kMaxBlockPoints; ++i) w.add({1, 2, 3, 4, 5});
  w.finish();
  Bytes all;
  for (int i = 0; i < 20; ++i) all.insert(all.end(), block.begin(), block.end());
  MessageFramer f;
  std::size_t messages = 0;
  for (std::size_t at = 0; at < all.size(); at += 40000) {
    f.feed(std::span(all).subspan(at, std::min<std::size_t>(40000, all.size() - at)));
    for (auto m = f.next(); m && !m->empty(); m = f.next()) {
      EXPECT_TRUE(std::equal(m->begin(), m->end(), block.begin(), block.end()));
      ++messages;
    }
  }
  EXPECT_EQ(messages, 20u);
}

TEST(MessageFramer, RefusesSizesBelowTheHeaderAndAboveTheLimit) {
  for (std::uint32_t size : {0u, 7u}) {
    MessageFramer f;
    const Bytes b = with_u32(Bytes(8, 0), 0, size);
    f.feed(b);
    EXPECT_FALSE(f.next()) << size;
  }
  MessageFramer small(kMaxClientMessage);
  small.feed(with_u32(Bytes(4, 0), 0, kMaxClientMessage + 1));
  auto m = small.next();
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("broken"), std::string::npos);
  MessageFramer fits(kMaxClientMessage);
  fits.feed(bytes_of(Subscribe{}));
  auto ok = fits.next();
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->size(), 16u);
}

TEST(MessageFramer, WaitsForTheRestOfAMessage) {
  const Bytes b = bytes_of(Gap{1, 2, 3});
  MessageFramer f;
  f.feed(std::span(b).first(3));
  auto m = f.next();
  ASSERT_TRUE(m);
  EXPECT_TRUE(m->empty());
  f.feed(std::span(b).subspan(3, 10));
  m = f.next();
  ASSERT_TRUE(m);
  EXPECT_TRUE(m->empty());
  EXPECT_EQ(f.buffered(), 13u);
  f.feed(std::span(b).subspan(13));
  m = f.next();
  ASSERT_TRUE(m);
  EXPECT_EQ(Bytes(m->begin(), m->end()), b);
}

}  // namespace
}  // namespace yawscan::drivers::stream