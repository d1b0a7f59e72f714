// LMS 2xx requests and reply decoders.
#include "yawscan/drivers/lms/lms_messages.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "yawscan/drivers/lms/lms_framer.hpp"

namespace yawscan::drivers::lms {
namespace {

Bytes hex(const std::string& text) {
  std::istringstream in(text);
  Bytes out;
  unsigned v = 0;
  while (in >> std::hex >> v) out.push_back(static_cast<std::uint8_t>(v));
  return out;
}

// Frames `bytes` (one complete telegram) and hands the frame to `check`.
template <class F>
void with_frame(const Bytes& bytes, F&& check) {
  Framer framer;
  int n = 0;
  framer.feed(bytes, [&](Framer::Event e, const Frame& f) {
    ASSERT_EQ(e, Framer::Event::kTelegram);
    ++n;
    check(f);
  });
  ASSERT_EQ(n, 1) << "not exactly one telegram";
}

TEST(LmsRequests, MatchTheReferenceBytes) {
  EXPECT_EQ(request_status(), hex("02 00 01 00 31 15 12"));
  EXPECT_EQ(request_operating_mode(OperatingMode::kContinuous), hex("02 00 02 00 20 24 34 08"));
  EXPECT_EQ(request_operating_mode(OperatingMode::kOnRequest), hex("02 00 02 00 20 25 35 08"));
  EXPECT_EQ(request_baud(Baud::k38400), hex("02 00 02 00 20 40 50 08"));
  EXPECT_EQ(request_baud(Baud::k19200), hex("02 00 02 00 20 41 51 08"));
  EXPECT_EQ(request_baud(Baud::k9600), hex("02 00 02 00 20 42 52 08"));
  EXPECT_EQ(request_baud(Baud::k500000), hex("02 00 02 00 20 48 58 08"));
  EXPECT_EQ(request_installation_mode(), hex("02 00 0A 00 20 00 53 49 43 4B 5F 4C 4D 53 BE C5"));
  EXPECT_EQ(request_scan(), hex("02 00 02 00 30 01 31 18"));
  EXPECT_EQ(request_type(), hex("02 00 01 00 3A 1E 12"));
  EXPECT_EQ(request_read_config(), hex("02 00 01 00 74 50 12"));
  EXPECT_EQ(request_errors(), hex("02 00 01 00 32 16 12"));
  EXPECT_EQ(request_reset(), hex("02 00 01 00 10 34 12"));
  EXPECT_EQ(request_variant({180, 100}), hex("02 00 05 00 3B B4 00 64 00 97 49"));
  EXPECT_EQ(request_variant({180, 50}), hex("02 00 05 00 3B B4 00 32 00 3B 1F"));
  EXPECT_EQ(request_variant({100, 100}), hex("02 00 05 00 3B 64 00 64 00 1D 0F"));
  EXPECT_EQ(request_variant({100, 50}), hex("02 00 05 00 3B 64 00 32 00 B1 59"));
  EXPECT_EQ(request_variant({100, 25}), hex("02 00 05 00 3B 64 00 19 00 E7 72"));
}

TEST(LmsRequests, WriteConfigCarries34Bytes) {
  ConfigBlock c;
  c.set_units(Units::kMm);
  const Bytes r = request_write_config(c);
  EXPECT_EQ(r.size(), 34u + 7u);
  EXPECT_EQ(r[2], 35);  // LEN = cmd + 34
  EXPECT_EQ(r[4], 0x77);
  EXPECT_EQ(r[5 + 6], 0x01);
}

TEST(LmsBaud, CodesAndStatusCodes) {
  EXPECT_EQ(status_code_for(Baud::k9600), 0x8067);
  EXPECT_EQ(status_code_for(Baud::k19200), 0x8033);
  EXPECT_EQ(status_code_for(Baud::k38400), 0x8019);
  EXPECT_EQ(status_code_for(Baud::k500000), 0x8001);
  EXPECT_EQ(baud_from_status_code(0x8019), Baud::k38400);
  EXPECT_FALSE(baud_from_status_code(0x1234).has_value());
}

TEST(LmsVariant, ValuesAndStartAngles) {
  EXPECT_EQ((Variant{180, 100}).values(), 181u);
  EXPECT_EQ((Variant{180, 50}).values(), 361u);
  EXPECT_EQ((Variant{100, 100}).values(), 101u);
  EXPECT_EQ((Variant{100, 50}).values(), 201u);
  EXPECT_EQ((Variant{100, 25}).values(), 401u);
  EXPECT_DOUBLE_EQ((Variant{100, 25}).start_deg(), 40.0);
  EXPECT_FALSE((Variant{180, 25}).valid());  // 0.25 deg only over 100 deg
  EXPECT_FALSE((Variant{90, 100}).valid());
}

TEST(LmsReplies, ModeReplyOkAndRefused) {
  with_frame(hex("02 80 03 00 A0 00 10 16 0A"), [](const Frame& f) {
    auto r = decode_mode_reply(f);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->result, ModeResult::kOk);
    EXPECT_EQ(r->status.raw, 0x10);
    EXPECT_EQ(r->status.family(), 2);
    EXPECT_FALSE(r->status.error());
  });
  with_frame(hex("02 80 03 00 A0 01 10 14 0B"), [](const Frame& f) {
    EXPECT_EQ(decode_mode_reply(f)->result, ModeResult::kBadPassword);
  });
}

TEST(LmsReplies, NotAcknowledgedIsRecognised) {
  with_frame(hex("02 80 03 00 92 00 10 DE 6E"), [](const Frame& f) {
    EXPECT_TRUE(is_not_acknowledged(f));
    EXPECT_FALSE(decode_mode_reply(f));  // and is not mistaken for an A0
  });
}

TEST(LmsReplies, VariantReply) {
  with_frame(hex("02 80 07 00 BB 01 B4 00 32 00 10 03 9D"), [](const Frame& f) {
    auto r = decode_variant_reply(f);
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->accepted);
    EXPECT_EQ(r->variant, (Variant{180, 50}));
  });
}

TEST(LmsReplies, ScanFromTheReferenceVector) {
  with_frame(hex("02 80 0A 00 B0 03 40 E8 03 D0 07 F7 1F 10 36 A1"), [](const Frame& f) {
    Scan s;
    ASSERT_TRUE(decode_scan(f, s));
    EXPECT_EQ(s.count.values, 3);
    EXPECT_EQ(s.count.units, Units::kMm);
    EXPECT_FALSE(s.count.partial);
    const Value a = decode_value(s.raw[0], MeasuringMode::k8mFieldsDazzle);
    const Value b = decode_value(s.raw[1], MeasuringMode::k8mFieldsDazzle);
    const Value c = decode_value(s.raw[2], MeasuringMode::k8mFieldsDazzle);
    EXPECT_TRUE(a.valid());
    EXPECT_EQ(a.distance, 1000);
    EXPECT_EQ(b.distance, 2000);
    EXPECT_FALSE(c.valid());
    EXPECT_EQ(c.invalid, Invalid::kBeyondMax);  // 8183 is "> max", never a range
    EXPECT_EQ(s.status.raw, 0x10);
  });
}

TEST(LmsReplies, ScanWhoseCountDisagreesWithItsLengthIsRefused) {
  // Claims 4 values but carries 3.
  Bytes data = {0x04, 0x40, 0xE8, 0x03, 0xD0, 0x07, 0xF7, 0x1F};
  with_frame(encode_reply(kScanData, data, 0x10), [](const Frame& f) {
    Scan s;
    auto r = decode_scan(f, s);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("claims 4 values"), std::string::npos);
  });
}

TEST(LmsReplies, ScanWithRealTimeIndexBytes) {
  Bytes data = {0x01, 0x40, 0x10, 0x00, 0x07, 0x09};  // one value, then two index bytes
  with_frame(encode_reply(kScanData, data, 0x10), [](const Frame& f) {
    Scan s;
    ASSERT_TRUE(decode_scan(f, s));
    EXPECT_EQ(s.extra_bytes, 2);
    EXPECT_EQ(s.raw[0], 0x0010);
  });
}

TEST(LmsCount, PartialIndexAndUnits) {
  const CountWord c = decode_count(0x69 | (0x41 << 8));
  EXPECT_EQ(c.values, 361);
  EXPECT_EQ(c.units, Units::kMm);
  const CountWord cm = decode_count(0x0169);
  EXPECT_EQ(cm.units, Units::kCm);
  const CountWord p = decode_count(encode_count({180, true, 2, Units::kCm}));
  EXPECT_TRUE(p.partial);
  EXPECT_EQ(p.partial_index, 2);
  EXPECT_EQ(p.values, 180);
  EXPECT_FALSE(decode_count(0xC000 | 181).units.has_value());  // 11: invalid unit code
}

struct ModeCase {
  MeasuringMode mode;
  int bits;
};

class ValueLayout : public ::testing::TestWithParam<ModeCase> {};

TEST_P(ValueLayout, ReservedCodesAreInvalidNeverRanges) {
  const auto [mode, bits] = GetParam();
  const std::uint16_t max = static_cast<std::uint16_t>((1u << bits) - 1u);
  EXPECT_EQ(decode_value(max, mode).invalid, Invalid::kNoReturn);
  EXPECT_EQ(decode_value(max - 1, mode).invalid, Invalid::kDazzled);
  EXPECT_EQ(decode_value(max - 2, mode).invalid, Invalid::kOverflow);
  EXPECT_EQ(decode_value(max - 4, mode).invalid, Invalid::kLowSignal);
  EXPECT_EQ(decode_value(max - 5, mode).invalid, Invalid::kChannelError);
  EXPECT_EQ(decode_value(max - 8, mode).invalid, Invalid::kBeyondMax);
  EXPECT_EQ(decode_value(max - 3, mode).invalid, Invalid::kReserved);
  EXPECT_TRUE(decode_value(max - 9, mode).valid());
  EXPECT_EQ(decode_value(max - 9, mode).distance, max - 9);
}

TEST_P(ValueLayout, EncodeDecodeRoundTrips) {
  const auto [mode, bits] = GetParam();
  for (const int d : {0, 1, 1234, 4000}) {
    Value v;
    v.distance = static_cast<std::uint16_t>(std::min<int>(d, (1 << bits) - 10));
    v.flags = kFieldA;
    v.reflectivity = 1;
    const Value back = decode_value(encode_value(v, mode), mode);
    EXPECT_TRUE(back.valid());
    EXPECT_EQ(back.distance, v.distance);
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, ValueLayout,
                         ::testing::Values(ModeCase{MeasuringMode::k8mFieldsDazzle, 13},
                                           ModeCase{MeasuringMode::k8mReflectivity8, 13},
                                           ModeCase{MeasuringMode::k8mFieldsABC, 13},
                                           ModeCase{MeasuringMode::k16mReflectivity4, 14},
                                           ModeCase{MeasuringMode::k16mFieldsAB, 14},
                                           ModeCase{MeasuringMode::k32mReflector, 15},
                                           ModeCase{MeasuringMode::k32mFieldA, 15},
                                           ModeCase{MeasuringMode::k32mImmediate, 16}));

TEST(LmsValues, Mode00FlagsAndDazzleBit) {
  const Value v = decode_value(static_cast<std::uint16_t>(0x2000 | 0x4000 | 500),
                               MeasuringMode::k8mFieldsDazzle);
  EXPECT_TRUE(v.valid());
  EXPECT_EQ(v.flags, kFieldA | kFieldB);
  const Value dazzled =
      decode_value(static_cast<std::uint16_t>(0x8000 | 500), MeasuringMode::k8mFieldsDazzle);
  EXPECT_FALSE(dazzled.valid());
  EXPECT_EQ(dazzled.invalid, Invalid::kDazzled);
}

TEST(LmsValues, ReflectivityBits) {
  EXPECT_EQ(
      decode_value(static_cast<std::uint16_t>((5u << 13) | 100), MeasuringMode::k8mReflectivity8)
          .reflectivity,
      5);
  EXPECT_EQ(
      decode_value(static_cast<std::uint16_t>((3u << 14) | 100), MeasuringMode::k16mReflectivity4)
          .reflectivity,
      3);
  EXPECT_EQ(decode_value(static_cast<std::uint16_t>(0x8000 | 100), MeasuringMode::k32mReflector)
                .reflectivity,
            1);
  EXPECT_EQ(decode_value(0x8000 | 100, MeasuringMode::k32mFieldA).flags, kFieldA);
}

TEST(LmsReplies, StatusBlockRoundTripsTheFieldsHostsUse) {
  StatusBlock s;
  s.software_version = "X01.27";
  s.operating_mode = 0x25;
  s.measuring_mode = 0x00;
  s.variant = {100, 25};
  s.baud_code = status_code_for(Baud::k38400);
  s.address = 0;
  s.units = Units::kMm;
  s.boot_prom_version = "B01.01";
  const auto block = encode_status_block(s);
  with_frame(encode_reply(kStatusReply, block, 0x10), [&](const Frame& f) {
    auto r = decode_status_reply(f);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->software_version, "X01.27");
    EXPECT_EQ(r->operating_mode, 0x25);
    EXPECT_EQ(r->variant, (Variant{100, 25}));
    EXPECT_EQ(r->baud, Baud::k38400);
    EXPECT_EQ(r->units, Units::kMm);
    EXPECT_EQ(r->boot_prom_version, "B01.01");
  });
  EXPECT_EQ(encode_reply(kStatusReply, block, 0x10)[2], 154);  // LEN 154, as real units send
}

TEST(LmsReplies, ConfigAndWriteConfig) {
  ConfigBlock c;
  c.bytes[0] = 0x11;
  c.set_measuring_mode(MeasuringMode::k16mReflectivity4);
  c.set_units(Units::kMm);
  with_frame(encode_reply(kConfigReply, c.bytes, 0x10), [&](const Frame& f) {
    auto r = decode_config_reply(f);
    ASSERT_TRUE(r);
    EXPECT_EQ(*r, c);
    EXPECT_EQ(r->measuring_mode(), 0x03);
  });
  Bytes f7 = {0x01};
  f7.insert(f7.end(), c.bytes.begin(), c.bytes.end());
  with_frame(encode_reply(kWriteConfigReply, f7, 0x10), [&](const Frame& f) {
    auto r = decode_write_config_reply(f);
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->accepted);
    EXPECT_EQ(r->stored, c);
  });
}

TEST(LmsReplies, TypeAndPowerOnText) {
  const std::string type = "LMS291;S05    ";
  with_frame(encode_reply(kTypeReply, Bytes(type.begin(), type.end()), 0x10),
             [](const Frame& f) { EXPECT_EQ(decode_type_reply(f)->text, "LMS291;S05"); });
  const std::string power = "LMS291;S05 V02.10";
  with_frame(encode_reply(kPowerOn, Bytes(power.begin(), power.end()), 0x10),
             [](const Frame& f) { EXPECT_EQ(decode_power_on(f)->text, "LMS291;S05 V02.10"); });
}

TEST(LmsReplies, WrongReplyCodeIsAParseError) {
  with_frame(hex("02 80 03 00 A0 00 10 16 0A"), [](const Frame& f) {
    Scan s;
    auto r = decode_scan(f, s);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, core::ErrorCode::kParse);
  });
}

}  // namespace
}  // namespace yawscan::drivers::lms
