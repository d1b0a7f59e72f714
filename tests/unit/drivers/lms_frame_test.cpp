// The LMS 2xx checksum and framing against every vector of the protocol reference.
#include "yawscan/drivers/lms/lms_frame.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <vector>

namespace yawscan::drivers::lms {
namespace {

std::vector<std::uint8_t> hex(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::uint8_t> out;
  unsigned v = 0;
  while (in >> std::hex >> v) out.push_back(static_cast<std::uint8_t>(v));
  return out;
}

// Complete telegrams from shared/reference/lms2xx-protocol.md §3.
const char* const kVectors[] = {
    "02 00 01 00 31 15 12",
    "02 00 02 00 20 24 34 08",
    "02 00 02 00 20 25 35 08",
    "02 00 02 00 20 40 50 08",
    "02 00 02 00 20 41 51 08",
    "02 00 02 00 20 42 52 08",
    "02 00 02 00 20 48 58 08",
    "02 00 0A 00 20 00 53 49 43 4B 5F 4C 4D 53 BE C5",
    "02 00 02 00 30 01 31 18",
    "02 00 01 00 3A 1E 12",
    "02 00 01 00 74 50 12",
    "02 00 01 00 32 16 12",
    "02 00 01 00 10 34 12",
    "02 00 05 00 3B B4 00 64 00 97 49",
    "02 00 05 00 3B B4 00 32 00 3B 1F",
    "02 00 05 00 3B 64 00 64 00 1D 0F",
    "02 00 05 00 3B 64 00 32 00 B1 59",
    "02 00 05 00 3B 64 00 19 00 E7 72",
    "02 80 03 00 A0 00 10 16 0A",
    "02 80 07 00 BB 01 B4 00 32 00 10 03 9D",
    "02 80 07 00 BB 01 64 00 64 00 10 4F BD",
    "02 80 03 00 A0 01 10 14 0B",
    "02 80 03 00 92 00 10 DE 6E",
    "02 80 0A 00 B0 03 40 E8 03 D0 07 F7 1F 10 36 A1",
};

class ChecksumVector : public ::testing::TestWithParam<const char*> {};

TEST_P(ChecksumVector, MatchesTheReference) {
  const auto t = hex(GetParam());
  const std::uint16_t crc = checksum(std::span(t).first(t.size() - 2));
  EXPECT_EQ(crc & 0xFF, t[t.size() - 2]);
  EXPECT_EQ(crc >> 8, t[t.size() - 1]);
}

TEST_P(ChecksumVector, EncodeFrameReproducesTheTelegram) {
  const auto t = hex(GetParam());
  const bool reply = t[1] >= 0x80;
  const std::size_t len = t[2] | (std::size_t{t[3]} << 8);
  const std::size_t data_size = len - 1 - (reply ? 1 : 0);
  const std::span<const std::uint8_t> data(t.data() + 5, data_size);
  const std::uint8_t status = reply ? t[5 + data_size] : 0;
  std::vector<std::uint8_t> out(t.size());
  ASSERT_EQ(encode_frame(t[1], t[4], data, reply ? &status : nullptr, out), t.size());
  EXPECT_EQ(out, t);
}

INSTANTIATE_TEST_SUITE_P(Reference, ChecksumVector, ::testing::ValuesIn(kVectors));

TEST(Checksum, WorkedExampleTrace) {
  const std::uint8_t status_request[] = {0x02, 0x00, 0x01, 0x00, 0x31};
  EXPECT_EQ(checksum(status_request), 0x1215);
}

TEST(EncodeFrame, RefusesWhatDoesNotFit) {
  std::vector<std::uint8_t> data(kMaxLen, 0);  // LEN would be 813
  std::vector<std::uint8_t> out(kMaxTelegram + 10);
  EXPECT_EQ(encode_frame(kHostAddress, 0x77, data, nullptr, out), 0u);
  std::vector<std::uint8_t> small(5);
  EXPECT_EQ(encode_frame(kHostAddress, 0x31, {}, nullptr, small), 0u);  // needs 7
}

}  // namespace
}  // namespace yawscan::drivers::lms
