// Cloud file formats (PLY, PCD, 3DTK, CSV): round trips, the exact layouts, the 3DTK frame
// conversion, untrusted input; and the Cloud container they fill (capacity, drops, no
// reallocation). Reads ../shared/data/3dtk_dat/ in place when it is there.
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/formats/cloud_format.hpp"
#include "yawscan/core/formats/csv.hpp"
#include "yawscan/core/formats/pcd.hpp"
#include "yawscan/core/formats/ply.hpp"
#include "yawscan/core/formats/three_dtk.hpp"

namespace yawscan::core::formats {
namespace {

const std::string kShared3dtk = std::string(YAWSCAN_SOURCE_DIR) + "/../shared/data/3dtk_dat/";

StampedPose pose_at(std::int64_t ns, Eigen::Vector3d t, const Eigen::Quaterniond& q) {
  StampedPose p;
  p.time = mono_from_ns(ns);
  p.translation = t;
  p.rotation = q;
  return p;
}

Eigen::Quaterniond rpy(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

// A small deterministic cloud with every field, the track, the origin and the mount set.
Cloud sample_cloud(std::size_t n = 40) {
  Cloud c;
  c.index = 7;
  c.pattern = ScanPattern::kYawingTop;
  c.mount.pattern = ScanPattern::kYawingTop;
  c.mount.drive_in_base.linear() = rpy(0.01, -0.02, 0.3).toRotationMatrix();
  c.mount.drive_in_base.translation() = Eigen::Vector3d(0.12, -0.03, 0.45);
  c.mount.lms_in_drive = Eigen::Vector3d(0.0, 0.021, 0.07);
  c.origin = pose_at(12345678901234, {1.25, -2.5, 0.125}, rpy(0.02, -0.01, 1.1));
  c.dropped = 3;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f);
  for (std::size_t i = 0; i < n; ++i) {
    CloudPoint p;
    p.world = {u(rng), u(rng), u(rng)};
    p.sensor = {u(rng), u(rng), u(rng) * 1e-3f};
    p.range_m = std::fabs(u(rng));
    p.theta_rad = std::fabs(u(rng)) / 5.0f;
    p.phi_rad = std::fabs(u(rng)) / 10.0f;
    p.intensity = std::fabs(u(rng)) / 30.0f;
    p.time = mono_from_ns(12345678901234 + static_cast<std::int64_t>(i) * 13333337);
    p.line = static_cast<std::uint32_t>(i / 4) + (i == n - 1 ? 4000000000u : 0u);
    p.beam = static_cast<std::uint16_t>(i % 4 == 3 ? 65535 : i % 4);
    c.push(p);
  }
  for (std::size_t k = 0; k < n / 4; ++k) {
    c.push_track(pose_at(12345678901234 + static_cast<std::int64_t>(k) * 53333331,
                         {1.25 + 0.1 * static_cast<double>(k), -2.5, 0.125},
                         rpy(0.02, -0.01, 1.1 + 0.01 * static_cast<double>(k))));
  }
  return c;
}

// One point, one pose, round numbers: for the exact texts.
Cloud tiny_cloud() {
  Cloud c;
  c.index = 7;
  c.origin = pose_at(1500000000, {1, 2, 3}, Eigen::Quaterniond::Identity());
  c.dropped = 2;
  CloudPoint p;
  p.world = {1, 2, 3};
  p.sensor = {0.5f, 0.25f, 0.125f};
  p.range_m = 2.5f;
  p.theta_rad = 0.75f;
  p.phi_rad = 1.25f;
  p.intensity = 0.5f;
  p.time = mono_from_ns(1500000001);
  p.line = 0;
  p.beam = 3;
  c.push(p);
  c.push_track(pose_at(1500000000, {1, 2, 3}, Eigen::Quaterniond::Identity()));
  return c;
}

template <class T>
void expect_bits_equal(const std::vector<T>& a, const std::vector<T>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  if (a.empty()) return;
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(T)), 0) << what;
}

void expect_same_points(const Cloud& a, const Cloud& b) {
  expect_bits_equal(a.x, b.x, "x");
  expect_bits_equal(a.y, b.y, "y");
  expect_bits_equal(a.z, b.z, "z");
  expect_bits_equal(a.sx, b.sx, "sx");
  expect_bits_equal(a.sy, b.sy, "sy");
  expect_bits_equal(a.sz, b.sz, "sz");
  expect_bits_equal(a.range_m, b.range_m, "range");
  expect_bits_equal(a.theta_rad, b.theta_rad, "theta");
  expect_bits_equal(a.phi_rad, b.phi_rad, "phi");
  expect_bits_equal(a.intensity, b.intensity, "intensity");
  expect_bits_equal(a.time_ns, b.time_ns, "time");
  expect_bits_equal(a.line, b.line, "line");
  expect_bits_equal(a.beam, b.beam, "beam");
  EXPECT_EQ(a.start, b.start);
  EXPECT_EQ(a.end, b.end);
}

void expect_same_pose(const StampedPose& a, const StampedPose& b) {
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.translation, b.translation);
  EXPECT_EQ(a.rotation.coeffs(), b.rotation.coeffs());
}

void expect_same_cloud(const Cloud& a, const Cloud& b, bool with_track = true) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.pattern, b.pattern);
  EXPECT_EQ(a.mount.pattern, b.mount.pattern);
  EXPECT_TRUE(a.mount.drive_in_base.isApprox(b.mount.drive_in_base, 1e-15));
  EXPECT_EQ(a.mount.lms_in_drive, b.mount.lms_in_drive);
  expect_same_pose(a.origin, b.origin);
  EXPECT_EQ(a.dropped, b.dropped);
  expect_same_points(a, b);
  if (!with_track) return;
  ASSERT_EQ(a.track.size(), b.track.size());
  for (std::size_t i = 0; i < a.track.size(); ++i) expect_same_pose(a.track[i], b.track[i]);
}

// ---- Cloud

TEST(CloudContainer, PushRefusesPointsBeyondTheCapacityAndCountsThem) {
  Cloud c;
  c.reserve(3, 1);
  CloudPoint p;
  for (int i = 0; i < 5; ++i) {
    p.time = mono_from_ns(i);
    EXPECT_EQ(c.push(p), i < 3);
  }
  EXPECT_EQ(c.size(), 3u);
  EXPECT_EQ(c.dropped, 2u);
  EXPECT_EQ(c.end, mono_from_ns(2));  // the refused points do not move the end
  EXPECT_TRUE(c.push_track(StampedPose{}));
  EXPECT_FALSE(c.push_track(StampedPose{}));
}

TEST(CloudContainer, ClearKeepsTheCapacityAndResetsThePerCloudFields) {
  Cloud c;
  c.reserve(4, 2);
  c.index = 9;
  c.dropped = 5;
  c.push(CloudPoint{});
  c.push_track(StampedPose{});
  c.clear();
  EXPECT_TRUE(c.empty());
  EXPECT_TRUE(c.track.empty());
  EXPECT_EQ(c.capacity(), 4u);
  EXPECT_EQ(c.index, 0u);
  EXPECT_EQ(c.dropped, 0u);
  EXPECT_GE(c.x.capacity(), 4u);
  EXPECT_GE(c.track.capacity(), 2u);
}

TEST(CloudContainer, NoReallocationAfterReserveAcrossClear) {
  Cloud c;
  c.reserve(100, 10);
  const float* x = c.x.data();
  const float* sz = c.sz.data();
  const std::int64_t* t = c.time_ns.data();
  const std::uint16_t* beam = c.beam.data();
  const StampedPose* track = c.track.data();
  for (int round = 0; round < 2; ++round) {
    for (int i = 0; i < 120; ++i) c.push(CloudPoint{});
    for (int i = 0; i < 12; ++i) c.push_track(StampedPose{});
    EXPECT_EQ(c.size(), 100u);
    EXPECT_EQ(c.track.size(), 10u);
    EXPECT_EQ(c.x.data(), x);
    EXPECT_EQ(c.sz.data(), sz);
    EXPECT_EQ(c.time_ns.data(), t);
    EXPECT_EQ(c.beam.data(), beam);
    EXPECT_EQ(c.track.data(), track);
    c.clear();
  }
}

TEST(CloudContainer, PointReturnsWhatWasPushed) {
  const Cloud c = sample_cloud(8);
  const CloudPoint p = c.point(5);
  EXPECT_EQ(p.world.x(), c.x[5]);
  EXPECT_EQ(p.sensor.z(), c.sz[5]);
  EXPECT_EQ(to_ns(p.time), c.time_ns[5]);
  EXPECT_EQ(p.beam, c.beam[5]);
  EXPECT_EQ(c.start, mono_from_ns(c.time_ns.front()));
  EXPECT_EQ(c.end, mono_from_ns(c.time_ns.back()));
}

// ---- Names

TEST(CloudFormat, NamesRoundTripAndUnknownNamesListTheValidOnes) {
  for (auto f : kCloudFormats) {
    auto parsed = parse_cloud_format(to_string(f));
    ASSERT_TRUE(parsed) << to_string(f);
    EXPECT_EQ(*parsed, f);
  }
  EXPECT_EQ(cloud_format_names(), "ply, ply_ascii, pcd, pcd_ascii, 3dtk, 3dtk_reflectance, csv");
  auto bad = parse_cloud_format("las");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(bad.error().message.find("'las' is not one of ply, ply_ascii"), std::string::npos);
}

TEST(CloudFormat, EncodeCloudNamesTheFilesOfEachFormat) {
  const Cloud c = tiny_cloud();
  EXPECT_EQ(encode_cloud(c, CloudFormat::kPly).at(0).extension, ".ply");
  EXPECT_EQ(encode_cloud(c, CloudFormat::kPcdAscii).at(0).extension, ".pcd");
  const auto tdtk = encode_cloud(c, CloudFormat::k3dtkReflectance);
  ASSERT_EQ(tdtk.size(), 2u);
  EXPECT_EQ(tdtk[0].extension, ".3d");
  EXPECT_EQ(tdtk[1].extension, ".pose");
  EXPECT_EQ(encode_cloud(c, CloudFormat::kCsv).at(0).extension, ".csv");
  EXPECT_EQ(encode_cloud(c, CloudFormat::kCsv)[0].bytes, encode_csv(c));
  EXPECT_EQ(encode_cloud(c, CloudFormat::kPly)[0].bytes, encode_ply(c, PlyEncoding::kBinary));
}

// ---- PLY

TEST(Ply, BinaryRoundTripKeepsEveryFieldBitIdentical) {
  const Cloud c = sample_cloud();
  auto back = decode_ply(encode_ply(c, PlyEncoding::kBinary));
  ASSERT_TRUE(back) << back.error().message;
  expect_same_cloud(c, *back);
}

TEST(Ply, AsciiRoundTripKeepsEveryFieldBitIdentical) {
  const Cloud c = sample_cloud();
  auto back = decode_ply(encode_ply(c, PlyEncoding::kAscii));
  ASSERT_TRUE(back) << back.error().message;
  expect_same_cloud(c, *back);
}

TEST(Ply, AsciiAndBinaryReadToTheSameCloud) {
  const Cloud c = sample_cloud(17);
  auto a = decode_ply(encode_ply(c, PlyEncoding::kAscii));
  auto b = decode_ply(encode_ply(c, PlyEncoding::kBinary));
  ASSERT_TRUE(a && b);
  expect_same_cloud(*a, *b);
}

TEST(Ply, EmptyCloudRoundTrips) {
  Cloud c;
  c.index = 3;
  auto back = decode_ply(encode_ply(c, PlyEncoding::kBinary));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_TRUE(back->empty());
  EXPECT_EQ(back->index, 3u);
}

TEST(Ply, AsciiFileIsTheDocumentedLayout) {
  EXPECT_EQ(encode_ply(tiny_cloud(), PlyEncoding::kAscii),
            "ply\n"
            "format ascii 1.0\n"
            "comment yawscan cloud 1\n"
            "comment scan 7 pattern yawing\n"
            "comment origin 1.500000000 1 2 3 1 0 0 0\n"
            "comment mount 0 0 0 1 0 0 0 0 0 0\n"
            "comment dropped 2\n"
            "element vertex 1\n"
            "property float x\n"
            "property float y\n"
            "property float z\n"
            "property float sensor_x\n"
            "property float sensor_y\n"
            "property float sensor_z\n"
            "property float range\n"
            "property float theta\n"
            "property float phi\n"
            "property float intensity\n"
            "property double time\n"
            "property uint line\n"
            "property ushort beam\n"
            "element pose 1\n"
            "property double time\n"
            "property double tx\n"
            "property double ty\n"
            "property double tz\n"
            "property double qw\n"
            "property double qx\n"
            "property double qy\n"
            "property double qz\n"
            "end_header\n"
            "1 2 3 0.5 0.25 0.125 2.5 0.75 1.25 0.5 1.500000001 0 3\n"
            "1.500000000 1 2 3 1 0 0 0\n");
}

TEST(Ply, BinaryRecordsAreLittleEndianAndPacked) {
  const std::string bin = encode_ply(tiny_cloud(), PlyEncoding::kBinary);
  const std::size_t data = bin.find("end_header\n") + 11;
  ASSERT_NE(bin.find("format binary_little_endian 1.0\n"), std::string::npos);
  ASSERT_EQ(bin.size() - data, 54u + 64u);  // 10 floats, a double, a uint, a ushort; 8 doubles
  const std::string x = bin.substr(data, 4);
  EXPECT_EQ(x, std::string("\x00\x00\x80\x3f", 4));  // 1.0f
  const std::string beam = bin.substr(data + 52, 2);
  EXPECT_EQ(beam, std::string("\x03\x00", 2));
  double t = 0;
  std::memcpy(&t, bin.data() + data + 40, 8);
  EXPECT_EQ(t, 1.500000001);
}

TEST(Ply, BinaryTimesRoundTripToTheNanosecondOverWeeksOfUptime) {
  Cloud c;
  for (std::int64_t ns :
       {std::int64_t{0}, std::int64_t{1}, std::int64_t{-1}, std::int64_t{999999999},
        std::int64_t{4000000000000001}, std::int64_t{4194303999999999}}) {
    CloudPoint p;
    p.time = mono_from_ns(ns);
    c.push(p);
  }
  auto back = decode_ply(encode_ply(c, PlyEncoding::kBinary));
  ASSERT_TRUE(back);
  expect_bits_equal(c.time_ns, back->time_ns, "time");
}

TEST(Ply, ReadsOtherProgramsMinimalFiles) {
  // A mesh from another tool: double x y z only, a face element with a list property.
  const std::string ascii =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info x\r\n"
      "element vertex 3\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\n"
      "element face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
      "0 0 0\r\n1 0 0\r\n0 1.5 -2\r\n3 0 1 2\r\n";
  auto a = decode_ply(ascii);
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_EQ(a->size(), 3u);
  EXPECT_EQ(a->y[2], 1.5f);
  EXPECT_EQ(a->z[2], -2.0f);
  EXPECT_EQ(a->range_m[2], 0.0f);
  EXPECT_EQ(a->time_ns[2], 0);
  EXPECT_TRUE(a->track.empty());

  // Binary float x y z with an extra uchar property, then a face.
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nproperty uchar red\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (float v : {1.0f, 2.0f, 3.0f}) bin.append(reinterpret_cast<const char*>(&v), 4);
  bin += '\x7f';
  for (float v : {-1.0f, -2.0f, -3.0f}) bin.append(reinterpret_cast<const char*>(&v), 4);
  bin += '\x01';
  bin += '\x02';
  for (std::int32_t i : {0, 1}) bin.append(reinterpret_cast<const char*>(&i), 4);
  auto b = decode_ply(bin);
  ASSERT_TRUE(b) << b.error().message;
  ASSERT_EQ(b->size(), 2u);
  EXPECT_EQ(b->x[1], -1.0f);
  EXPECT_EQ(b->z[0], 3.0f);
}

TEST(Ply, ReadsBigEndianFiles) {
  std::string bin =
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property double y\nproperty ushort beam\nend_header\n";
  bin += std::string("\x3f\x80\x00\x00", 4);                  // 1.0f
  bin += std::string("\xc0\x00\x00\x00\x00\x00\x00\x00", 8);  // -2.0
  bin += std::string("\x01\x02", 2);                          // 258
  auto c = decode_ply(bin);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->x[0], 1.0f);
  EXPECT_EQ(c->y[0], -2.0f);
  EXPECT_EQ(c->beam[0], 258);
}

TEST(Ply, EveryTruncationOfAFileIsAnError) {
  const std::string bin = encode_ply(sample_cloud(6), PlyEncoding::kBinary);
  const std::string txt = encode_ply(sample_cloud(6), PlyEncoding::kAscii);
  for (std::size_t n = 0; n < bin.size(); ++n) {
    EXPECT_FALSE(decode_ply(std::string_view(bin).substr(0, n))) << n;
  }
  // ASCII: every cut before the last value (a cut inside the last number still parses).
  const std::size_t last = txt.find_last_of(' ');
  for (std::size_t n = 0; n < last; ++n) {
    EXPECT_FALSE(decode_ply(std::string_view(txt).substr(0, n))) << n;
  }
}

TEST(Ply, HeaderCountsBeyondTheDataAreRefusedBeforeAllocating) {
  auto r = decode_ply(
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000000\n"
      "property float x\nend_header\n0123");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kParse);
  EXPECT_NE(r.error().message.find("claims 4000000000000 entries"), std::string::npos);
  // A list claiming more items than the bytes left.
  std::string list =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
      "element face 1\nproperty list uint int idx\nend_header\n";
  list += std::string(4, '\0') + std::string("\xff\xff\xff\x7f", 4);
  EXPECT_FALSE(decode_ply(list));
}

TEST(Ply, GarbledInputsNameWhatAndWhere) {
  auto not_ply = decode_ply("solid cube\n");
  ASSERT_FALSE(not_ply);
  EXPECT_NE(not_ply.error().message.find("not a PLY file"), std::string::npos);

  auto bad_type = decode_ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\n");
  ASSERT_FALSE(bad_type);
  EXPECT_NE(bad_type.error().message.find("header line 4: unknown property type 'real'"),
            std::string::npos);

  auto bad_value = decode_ply(
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty uint line\n"
      "end_header\n1 2\n3 x\n");
  ASSERT_FALSE(bad_value);
  EXPECT_NE(bad_value.error().message.find("data line 8 (vertex 1, property line): 'x'"),
            std::string::npos)
      << bad_value.error().message;

  auto negative_line =
      decode_ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty int line\nend_header\n-1\n");
  ASSERT_FALSE(negative_line);
  EXPECT_NE(negative_line.error().message.find("line is not an integer"), std::string::npos);

  auto bad_origin = decode_ply(
      "ply\nformat ascii 1.0\ncomment yawscan cloud 1\ncomment origin 1 2 3\n"
      "element vertex 0\nproperty float x\nend_header\n");
  ASSERT_FALSE(bad_origin);
  EXPECT_NE(bad_origin.error().message.find("header line 4: bad 'origin' line"), std::string::npos);

  auto future = decode_ply("ply\nformat ascii 1.0\ncomment yawscan cloud 2\nend_header\n");
  ASSERT_FALSE(future);
  EXPECT_NE(future.error().message.find("version"), std::string::npos);
}

// ---- PCD

TEST(Pcd, BinaryRoundTripKeepsEveryPointFieldAndTheOrigin) {
  const Cloud c = sample_cloud();
  auto back = decode_pcd(encode_pcd(c, PcdEncoding::kBinary));
  ASSERT_TRUE(back) << back.error().message;
  expect_same_cloud(c, *back, /*with_track=*/false);
  EXPECT_TRUE(back->track.empty());  // PCD has no place for it
}

TEST(Pcd, AsciiRoundTripEqualsTheBinaryOne) {
  const Cloud c = sample_cloud();
  auto a = decode_pcd(encode_pcd(c, PcdEncoding::kAscii));
  auto b = decode_pcd(encode_pcd(c, PcdEncoding::kBinary));
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b);
  expect_same_cloud(c, *a, false);
  expect_same_cloud(*a, *b, false);
}

TEST(Pcd, AsciiFileIsTheDocumentedLayout) {
  EXPECT_EQ(encode_pcd(tiny_cloud(), PcdEncoding::kAscii),
            "# .PCD v0.7 - Point Cloud Data file format\n"
            "# yawscan cloud 1\n"
            "# scan 7 pattern yawing\n"
            "# origin 1.500000000 1 2 3 1 0 0 0\n"
            "# mount 0 0 0 1 0 0 0 0 0 0\n"
            "# dropped 2\n"
            "VERSION 0.7\n"
            "FIELDS x y z intensity range theta phi time line beam sensor_x sensor_y sensor_z\n"
            "SIZE 4 4 4 4 4 4 4 8 4 2 4 4 4\n"
            "TYPE F F F F F F F F U U F F F\n"
            "COUNT 1 1 1 1 1 1 1 1 1 1 1 1 1\n"
            "WIDTH 1\n"
            "HEIGHT 1\n"
            "VIEWPOINT 1 2 3 1 0 0 0\n"
            "POINTS 1\n"
            "DATA ascii\n"
            "1 2 3 0.5 2.5 0.75 1.25 1.500000001 0 3 0.5 0.25 0.125\n");
}

TEST(Pcd, BinaryRecordsArePackedInFieldOrder) {
  const std::string bin = encode_pcd(tiny_cloud(), PcdEncoding::kBinary);
  const std::size_t data = bin.find("DATA binary\n") + 12;
  ASSERT_EQ(bin.size() - data, 54u);
  float intensity = 0, sz = 0;
  std::memcpy(&intensity, bin.data() + data + 12, 4);
  std::memcpy(&sz, bin.data() + data + 50, 4);
  EXPECT_EQ(intensity, 0.5f);
  EXPECT_EQ(sz, 0.125f);
}

TEST(Pcd, ReadsOtherProgramsFiles) {
  // PCL's PointXYZ in ASCII, organised 2 x 2 with a NaN point, no VIEWPOINT.
  auto a = decode_pcd(
      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 2\n"
      "POINTS 4\nDATA ascii\n1 2 3\n4 5 6\nnan nan nan\n7 8 9\n");
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_EQ(a->size(), 4u);
  EXPECT_EQ(a->z[3], 9.0f);
  EXPECT_TRUE(std::isnan(a->x[2]));
  EXPECT_EQ(a->intensity[0], 0.0f);
  EXPECT_EQ(a->origin.rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());

  // Binary with a padding field '_', a COUNT 3 field and a uint8 intensity.
  std::string bin =
      "# from another tool\nVERSION 0.7\nFIELDS x y z _ normal intensity\n"
      "SIZE 4 4 4 1 4 1\nTYPE F F F U F U\nCOUNT 1 1 1 4 3 1\nWIDTH 1\nHEIGHT 1\n"
      "VIEWPOINT 0.5 0 0 0 0 0 1\nPOINTS 1\nDATA binary\n";
  for (float v : {1.0f, 2.0f, 3.0f}) bin.append(reinterpret_cast<const char*>(&v), 4);
  bin += std::string(4, '\0');
  for (float v : {0.0f, 0.0f, 1.0f}) bin.append(reinterpret_cast<const char*>(&v), 4);
  bin += '\x80';
  auto b = decode_pcd(bin);
  ASSERT_TRUE(b) << b.error().message;
  ASSERT_EQ(b->size(), 1u);
  EXPECT_EQ(b->y[0], 2.0f);
  EXPECT_EQ(b->intensity[0], 128.0f);
  EXPECT_EQ(b->origin.translation.x(), 0.5);
  EXPECT_EQ(b->origin.rotation.z(), 1.0);
}

TEST(Pcd, ReadsBinaryCompressedFiles) {
  // Two points of x y (field-major: x0 x1 y0 y1), LZF: a 4-byte literal, a back-reference
  // repeating it (x1 = x0), then 8 literal bytes.
  const float x = 1.5f, y0 = -1.0f, y1 = 2.0f;
  std::string lzf;
  lzf += '\x03';
  lzf.append(reinterpret_cast<const char*>(&x), 4);
  lzf += static_cast<char>(2 << 5);  // length 2 + 2 = 4, offset high bits 0
  lzf += '\x03';                     // back 3 + 1 = 4 bytes
  lzf += '\x07';
  lzf.append(reinterpret_cast<const char*>(&y0), 4);
  lzf.append(reinterpret_cast<const char*>(&y1), 4);
  std::string pcd =
      "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"
      "DATA binary_compressed\n";
  const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(lzf.size()), 16};
  pcd.append(reinterpret_cast<const char*>(sizes), 8);
  pcd += lzf;
  auto c = decode_pcd(pcd);
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_EQ(c->size(), 2u);
  EXPECT_EQ(c->x[1], 1.5f);
  EXPECT_EQ(c->y[0], -1.0f);
  EXPECT_EQ(c->y[1], 2.0f);

  std::string corrupt = pcd;
  corrupt[corrupt.size() - lzf.size() + 6] = '\x1f';  // the back-reference reaches before the start
  EXPECT_FALSE(decode_pcd(corrupt));
}

TEST(Pcd, TruncatedOrInconsistentFilesAreErrors) {
  const std::string bin = encode_pcd(sample_cloud(5), PcdEncoding::kBinary);
  for (std::size_t n = 0; n < bin.size(); ++n) {
    EXPECT_FALSE(decode_pcd(std::string_view(bin).substr(0, n))) << n;
  }
  auto mismatch = decode_pcd("FIELDS x\nWIDTH 3\nHEIGHT 1\nPOINTS 4\nDATA ascii\n1\n2\n3\n4\n");
  ASSERT_FALSE(mismatch);
  EXPECT_NE(mismatch.error().message.find("POINTS 4 is not WIDTH x HEIGHT = 3"), std::string::npos);
  auto huge = decode_pcd("FIELDS x\nSIZE 4\nTYPE F\nWIDTH 100000000000\nDATA binary\nabcd");
  ASSERT_FALSE(huge);
  EXPECT_NE(huge.error().message.find("truncated"), std::string::npos);
  auto size_type = decode_pcd("FIELDS x\nSIZE 3\nTYPE F\nWIDTH 1\nDATA binary\nabc");
  ASSERT_FALSE(size_type);
  EXPECT_NE(size_type.error().message.find("SIZE 3 is not a PCD type"), std::string::npos);
  auto text = decode_pcd("hello world\n");
  ASSERT_FALSE(text);
  EXPECT_NE(text.error().message.find("not a PCD file"), std::string::npos);
  auto bad_value = decode_pcd("FIELDS x line\nSIZE 4 4\nTYPE F U\nWIDTH 1\nDATA ascii\n1 2.5\n");
  ASSERT_FALSE(bad_value);
  EXPECT_NE(bad_value.error().message.find("line 6 (field 'line'): '2.5'"), std::string::npos)
      << bad_value.error().message;
}

// ---- CSV

TEST(Csv, RoundTripKeepsEveryPointFieldTheOriginAndTheMountBitIdentical) {
  const Cloud c = sample_cloud();
  auto back = decode_csv(encode_csv(c));
  ASSERT_TRUE(back) << back.error().message;
  expect_same_cloud(c, *back, /*with_track=*/false);
  EXPECT_TRUE(back->track.empty());  // CSV has no place for it
}

TEST(Csv, FileIsTheDocumentedLayout) {
  EXPECT_EQ(encode_csv(tiny_cloud()),
            "# yawscan cloud 1\n"
            "# scan 7 pattern yawing\n"
            "# origin 1.500000000 1 2 3 1 0 0 0\n"
            "# mount 0 0 0 1 0 0 0 0 0 0\n"
            "# dropped 2\n"
            "x,y,z,intensity,range_m,theta_rad,phi_rad,time_ns,line,beam,sx,sy,sz\n"
            "1,2,3,0.5,2.5,0.75,1.25,1500000001,0,3,0.5,0.25,0.125\n");
}

TEST(Csv, ExtremeTimesNonFiniteValuesAndShortestFloatsRoundTrip) {
  Cloud c;
  CloudPoint p;
  for (std::int64_t t : {std::int64_t{-9'200'000'000'000'000'000}, std::int64_t{0},
                         std::int64_t{9'200'000'000'000'000'000}, std::int64_t{1}}) {
    p.time = mono_from_ns(t);
    p.world = {0.1f, std::numeric_limits<float>::infinity(), -1e-30f};
    p.range_m = std::numeric_limits<float>::quiet_NaN();
    p.intensity = std::numeric_limits<float>::denorm_min();
    p.line = 4294967295u;
    p.beam = 65535;
    c.push(p);
  }
  const std::string text = encode_csv(c);
  EXPECT_NE(text.find("\n0.1,inf,-1e-30,"), std::string::npos) << text;
  auto back = decode_csv(text);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->time_ns, c.time_ns);
  expect_bits_equal(back->x, c.x, "x");
  expect_bits_equal(back->y, c.y, "y");
  expect_bits_equal(back->z, c.z, "z");
  expect_bits_equal(back->intensity, c.intensity, "intensity");
  EXPECT_TRUE(std::isnan(back->range_m[0]));
  EXPECT_EQ(back->line, c.line);
  EXPECT_EQ(back->beam, c.beam);
}

TEST(Csv, ReadsColumnsByNameInAnyOrderIgnoringUnknownOnes) {
  // CloudCompare's export: a "//" header, upper case, colours; CRLF line ends, spaces.
  auto a =
      decode_csv("//X,Y,Z,R,G,B,Intensity\r\n1.5, -2, 3e1,255,0,0,0.25\r\n\r\n4,5,6,0,0,0,1\r\n");
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_EQ(a->size(), 2u);
  EXPECT_EQ(a->x[0], 1.5f);
  EXPECT_EQ(a->y[0], -2.0f);
  EXPECT_EQ(a->z[0], 30.0f);
  EXPECT_EQ(a->intensity[0], 0.25f);
  EXPECT_EQ(a->z[1], 6.0f);
  EXPECT_EQ(a->time_ns[1], 0);
  EXPECT_EQ(a->range_m[1], 0.0f);

  auto b = decode_csv("time_ns,z,beam,y,x\n-5,3,9,2,1\n");
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b->x[0], 1.0f);
  EXPECT_EQ(b->time_ns[0], -5);
  EXPECT_EQ(b->beam[0], 9);
  EXPECT_EQ(b->origin.rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());

  auto empty = decode_csv(std::string(kCsvHeader) + "\n");
  ASSERT_TRUE(empty) << empty.error().message;
  EXPECT_TRUE(empty->empty());
}

TEST(Csv, MalformedFilesAreRefusedNamingTheLine) {
  const std::string head = "# yawscan cloud 1\nx,y,z,line,time_ns\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "no header"},
      {"# only a comment\n", "no header"},
      {"1,2,3\n", "CSV line 1: expected the header line"},
      {"x,y,intensity\n1,2,3\n", "CSV line 1: expected the header line"},
      {"x,y,z,X\n", "CSV line 1: column 'x' appears twice"},
      {head + "1,2,3,4,5\n1,2,3,4\n", "CSV line 4: 4 fields for the header's 5 columns"},
      {head + "1,2,3,4,5,6\n", "CSV line 3: 6 fields"},
      {head + "1,two,3,4,5\n", "CSV line 3: column 'y': 'two' is not a number"},
      {head + "1,,3,4,5\n", "CSV line 3: column 'y': '' is not a number"},
      {head + "\n\n1,2,3,-1,5\n", "CSV line 5: column 'line': '-1' is not an integer"},
      {head + "1,2,3,4,5.5\n", "CSV line 3: column 'time_ns': '5.5' is not an integer"},
      {head + "1,2,3,4,9300000000000000000\n", "column 'time_ns'"},
      {"# yawscan cloud 1\n# origin 1 2\nx,y,z\n", "CSV line 2: bad 'origin' line"},
      {"# yawscan cloud 2\nx,y,z\n", "CSV line 1: unsupported yawscan cloud version"},
  };
  for (const auto& [text, expected] : cases) {
    auto r = decode_csv(text);
    ASSERT_FALSE(r) << text;
    EXPECT_EQ(r.error().code, ErrorCode::kParse);
    EXPECT_NE(r.error().message.find(expected), std::string::npos)
        << r.error().message << "\nexpected: " << expected;
  }
}

// ---- 3DTK

// 3DTK's EulerToMatrix4 (include/slam6d/globals.icc), transcribed: a column-major 4x4 matrix
// from a position and angles in radians.
void euler_to_matrix4_3dtk(const double* pos, const double* theta, double* m) {
  const double sx = std::sin(theta[0]), cx = std::cos(theta[0]);
  const double sy = std::sin(theta[1]), cy = std::cos(theta[1]);
  const double sz = std::sin(theta[2]), cz = std::cos(theta[2]);
  m[0] = cy * cz;
  m[1] = sx * sy * cz + cx * sz;
  m[2] = -cx * sy * cz + sx * sz;
  m[3] = 0.0;
  m[4] = -cy * sz;
  m[5] = -sx * sy * sz + cx * cz;
  m[6] = cx * sy * sz + sx * cz;
  m[7] = 0.0;
  m[8] = sy;
  m[9] = -sx * cy;
  m[10] = cx * cy;
  m[11] = 0.0;
  m[12] = pos[0];
  m[13] = pos[1];
  m[14] = pos[2];
  m[15] = 1;
}

// 3DTK's transform3: p' = M p with M column-major.
Eigen::Vector3d transform3_3dtk(const double* m, const Eigen::Vector3d& p) {
  return {p.x() * m[0] + p.y() * m[4] + p.z() * m[8] + m[12],
          p.x() * m[1] + p.y() * m[5] + p.z() * m[9] + m[13],
          p.x() * m[2] + p.y() * m[6] + p.z() * m[10] + m[14]};
}

Cloud cloud_of_points(const std::vector<Eigen::Vector3f>& points, const StampedPose& origin) {
  Cloud c;
  c.origin = origin;
  for (const auto& w : points) {
    CloudPoint p;
    p.world = w;
    p.intensity = 0.25f;
    c.push(p);
  }
  return c;
}

TEST(ThreeDtk, PointsAheadLeftAndUpLandOnThreeDtkAxesInCentimetres) {
  const Cloud c = cloud_of_points({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, StampedPose{});
  const ThreeDtkScan scan = encode_3dtk(c, false);
  // Ahead is 3DTK's +z, left its -x, up its +y.
  EXPECT_EQ(scan.points, "0 0 100\n-100 0 0\n0 100 0\n");
  EXPECT_EQ(scan.pose, "0 0 0\n0 0 0\n");
  EXPECT_EQ(encode_3dtk(c, true).points, "0 0 100 0.25\n-100 0 0 0.25\n0 100 0 0.25\n");
}

TEST(ThreeDtk, YawOfNinetyDegreesIsMinusNinetyAboutThreeDtksYAndRoundTrips) {
  const StampedPose origin = pose_at(
      0, {1, 2, 3},
      Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ())));
  const ThreeDtkPose p = to_3dtk_pose(origin.isometry());
  EXPECT_TRUE(p.translation_cm.isApprox(Eigen::Vector3d(-200, 300, 100), 1e-12));
  EXPECT_NEAR(p.angles_deg.x(), 0.0, 1e-9);
  EXPECT_NEAR(p.angles_deg.y(), -90.0, 1e-9);  // left-handed y up: a left turn is negative
  EXPECT_NEAR(p.angles_deg.z(), 0.0, 1e-9);
  EXPECT_TRUE(from_3dtk_pose(p).isApprox(origin.isometry(), 1e-12));

  // A point 1 m ahead of the yawed robot is 1 m to the world's left of it.
  const Cloud c = cloud_of_points({{1, 3, 3}}, origin);
  const ThreeDtkScan scan = encode_3dtk(c, false);
  double x3 = 0, y3 = 0, z3 = 0;
  std::istringstream(scan.points) >> x3 >> y3 >> z3;
  EXPECT_NEAR(x3, 0.0, 1e-9);
  EXPECT_NEAR(y3, 0.0, 1e-9);
  EXPECT_NEAR(z3, 100.0, 1e-9);
  auto back = decode_3dtk(scan.points, scan.pose);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_NEAR(back->x[0], 1.0f, 1e-6);
  EXPECT_NEAR(back->y[0], 3.0f, 1e-6);
  EXPECT_TRUE(back->origin.isometry().isApprox(origin.isometry(), 1e-12));
}

TEST(ThreeDtk, PoseMatchesThreeDtksOwnEulerToMatrix4) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-3.1, 3.1), pos(-50, 50);
  const Eigen::Matrix3d p = (Eigen::Matrix3d() << 0, -1, 0, 0, 0, 1, 1, 0, 0).finished();
  for (int i = 0; i < 200; ++i) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = rpy(angle(rng), i % 10 == 0 ? std::numbers::pi / 2 : angle(rng) / 2, angle(rng))
                     .toRotationMatrix();
    t.translation() = Eigen::Vector3d(pos(rng), pos(rng), pos(rng));
    const ThreeDtkPose tp = to_3dtk_pose(t);
    const double theta[3] = {tp.angles_deg.x() * std::numbers::pi / 180,
                             tp.angles_deg.y() * std::numbers::pi / 180,
                             tp.angles_deg.z() * std::numbers::pi / 180};
    double m[16];
    euler_to_matrix4_3dtk(tp.translation_cm.data(), theta, m);
    // 3DTK moves a local point (in its frame, cm) to where we put the world point.
    const Eigen::Vector3d local(pos(rng), pos(rng), pos(rng));
    const Eigen::Vector3d expected = 100.0 * (p * (t * local));
    EXPECT_TRUE(transform3_3dtk(m, 100.0 * (p * local)).isApprox(expected, 1e-9)) << i;
    EXPECT_TRUE(from_3dtk_pose(tp).isApprox(t, 1e-9)) << i;
  }
}

TEST(ThreeDtk, RoundTripPutsPointsBackInTheWorld) {
  const Cloud c = sample_cloud();
  for (bool reflectance : {false, true}) {
    const ThreeDtkScan scan = encode_3dtk(c, reflectance);
    auto back = decode_3dtk(scan.points, scan.pose);
    ASSERT_TRUE(back) << back.error().message;
    ASSERT_EQ(back->size(), c.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_NEAR(back->x[i], c.x[i], 1e-5);
      EXPECT_NEAR(back->y[i], c.y[i], 1e-5);
      EXPECT_NEAR(back->z[i], c.z[i], 1e-5);
      EXPECT_EQ(back->intensity[i], reflectance ? c.intensity[i] : 0.0f);
    }
    EXPECT_TRUE(back->origin.isometry().isApprox(c.origin.isometry(), 1e-12));
  }
}

TEST(ThreeDtk, ReadsTheLegacySizeLineAndFourColumns) {
  auto c = decode_3dtk("2 x 1\n100 0 0 0.5\n\n0 -50 25 1\n", "0 0 100\n0 0 0\n");
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_EQ(c->size(), 2u);
  EXPECT_NEAR(c->x[0], 1.0f, 1e-6);   // origin 1 m ahead
  EXPECT_NEAR(c->y[0], -1.0f, 1e-6);  // 3DTK +x is our right
  EXPECT_EQ(c->intensity[1], 1.0f);
  EXPECT_NEAR(c->z[1], -0.5f, 1e-6);
}

TEST(ThreeDtk, BadScanOrPoseTextIsAnErrorWithItsLine) {
  auto cols = decode_3dtk("1 2 3\n4 5\n", "0 0 0 0 0 0");
  ASSERT_FALSE(cols);
  EXPECT_NE(cols.error().message.find(".3d line 2: 2 columns"), std::string::npos);
  auto word = decode_3dtk("1 2 z\n", "0 0 0 0 0 0");
  ASSERT_FALSE(word);
  EXPECT_NE(word.error().message.find(".3d line 1: 'z' is not a number"), std::string::npos);
  EXPECT_FALSE(decode_3dtk("1 2 3\n", "0 0 0\n0 0\n"));
  EXPECT_FALSE(decode_3dtk("1 2 3\n", "0 0 0\n0 0 nan\n"));
  EXPECT_FALSE(decode_3dtk("1 2 3\n", "0 0 0\n0 0 0 7\n"));
  EXPECT_FALSE(decode_3dtk("1 2 3\n", ""));
}

TEST(ThreeDtk, ReadsTheShippedExampleScan) {
  std::ifstream points(kShared3dtk + "scan000.3d"), pose(kShared3dtk + "scan000.pose");
  if (!points || !pose) GTEST_SKIP() << "no " << kShared3dtk << " (shared data absent)";
  std::stringstream p, q;
  p << points.rdbuf();
  q << pose.rdbuf();
  auto c = decode_3dtk(p.str(), q.str());
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->size(), 81360u);  // one point per line, no size line
  // The first line is "10.1 0 0": 10.1 cm to 3DTK's right.
  EXPECT_NEAR(c->x[0], 0.0f, 1e-7);
  EXPECT_NEAR(c->y[0], -0.101f, 1e-7);
  EXPECT_NEAR(c->z[0], 0.0f, 1e-7);
  float max_range = 0, min_x = 0;
  for (std::size_t i = 0; i < c->size(); ++i) {
    max_range = std::max(max_range, Eigen::Vector3f(c->x[i], c->y[i], c->z[i]).norm());
    min_x = std::min(min_x, c->x[i]);
  }
  EXPECT_LT(max_range, 32.8f);  // the LMS's 16-bit mm limit
  EXPECT_GT(max_range, 10.0f);
  EXPECT_GE(min_x, -1e-3f);  // a front half-space scan (3DTK z >= 0)
}

TEST(ThreeDtk, FramesAreTheSameMotionAsThePoseTheyWereMadeFrom) {
  // A .frames line is EulerToMatrix4's matrix, column-major, and a type code.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-1.0, 1.0), pos(-300, 300);
  for (int i = 0; i < 50; ++i) {
    ThreeDtkPose tp;
    tp.translation_cm = {pos(rng), pos(rng), pos(rng)};
    tp.angles_deg = {angle(rng) * 20, angle(rng) * 170, angle(rng) * 20};
    const double theta[3] = {tp.angles_deg.x() * std::numbers::pi / 180,
                             tp.angles_deg.y() * std::numbers::pi / 180,
                             tp.angles_deg.z() * std::numbers::pi / 180};
    double m[16];
    euler_to_matrix4_3dtk(tp.translation_cm.data(), theta, m);
    std::ostringstream text;
    text.precision(17);
    text << "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 0\n";  // an earlier step
    for (double v : m) text << v << ' ';
    text << "2\n";
    const auto last = decode_3dtk_frames(text.str());
    ASSERT_TRUE(last) << last.error().message;
    EXPECT_TRUE(last->isApprox(from_3dtk_pose(tp), 1e-9)) << i;
  }
  EXPECT_FALSE(decode_3dtk_frames(""));
  EXPECT_FALSE(decode_3dtk_frames("1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n"));    // no type code
  EXPECT_FALSE(decode_3dtk_frames("2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 1\n"));  // not rigid
  EXPECT_FALSE(decode_3dtk_frames("1 0 0 0 0 1 0 0 0 0 1 0 0 0 x 1 1\n"));
  // inf - inf in the orthonormality check: NaN must fail it too.
  EXPECT_FALSE(decode_3dtk_frames("1e200 1e200 0 0 -1e200 1e200 0 0 0 0 1 0 0 0 0 1 1\n"));
}

TEST(ThreeDtk, ReadsTheShippedSlam6dFrames) {
  std::ifstream in(kShared3dtk + "scan001.frames");
  if (!in) GTEST_SKIP() << "no " << kShared3dtk << " (shared data absent)";
  std::stringstream text;
  text << in.rdbuf();
  const auto pose = decode_3dtk_frames(text.str());
  ASSERT_TRUE(pose) << pose.error().message;
  // The data's README: slam6D put scan001 at t = (-3.63, -9.08, 156.80) cm in 3DTK's frame, i.e.
  // 1.568 m ahead, 3.6 cm to the left and 9.1 cm down in ours.
  EXPECT_TRUE(pose->translation().isApprox(Eigen::Vector3d(1.56796, 0.036331, -0.0908315), 1e-5));
}

// ---- Untrusted bytes

TEST(CloudFormats, RandomlyDamagedFilesAreReadOrRefusedNeverCrash) {
  std::mt19937 rng(1);
  const Cloud c = sample_cloud(6);
  const std::vector<std::string> files = {
      encode_ply(c, PlyEncoding::kBinary), encode_ply(c, PlyEncoding::kAscii),
      encode_pcd(c, PcdEncoding::kBinary), encode_pcd(c, PcdEncoding::kAscii),
      encode_3dtk(c, true).points,         encode_csv(c)};
  int refused = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string f = files[static_cast<std::size_t>(i) % files.size()];
    for (int k = 0; k < 3; ++k) {
      f[std::uniform_int_distribution<std::size_t>(0, f.size() - 1)(rng)] =
          static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
    }
    bool ok = false;
    switch (i % 6) {
      case 0:
      case 1:
        ok = decode_ply(f).has_value();
        break;
      case 2:
      case 3:
        ok = decode_pcd(f).has_value();
        break;
      case 4:
        ok = decode_3dtk(f, "0 0 0 0 0 0").has_value();
        break;
      default:
        ok = decode_csv(f).has_value();
    }
    refused += ok ? 0 : 1;
  }
  EXPECT_GT(refused, 100);  // damage is noticed, not always silently accepted
}

}  // namespace
}  // namespace yawscan::core::formats
