// The 2D line map files: the JSON round trip (bit-exact numbers, NaN as null), the parser's
// errors naming the key, the SVG's parts, the PNG decoded back with libpng (segments dark,
// background white, y up, size capped), and the three files written atomically into a new dir.
#include "yawscan/drivers/map2d/line_map_files.hpp"

#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "yawscan/drivers/file_io.hpp"

namespace yawscan::drivers::map2d {
namespace {

namespace fs = std::filesystem;
using core::map2d::LineMap;
using core::map2d::MapFeature;
using core::map2d::PathPose;
using core::map2d::Pose2;
using core::map2d::Scan2;
using nlohmann::json;

MapFeature feature(std::uint32_t id, Pose2 frame, double s0, double s1) {
  MapFeature f;
  f.id = id;
  f.frame = frame;
  f.s0 = s0;
  f.s1 = s1;
  f.cov << 1e-4, 2e-6, 2e-6, 3e-5;
  f.observations = static_cast<int>(id) + 3;
  return f;
}

// A 10 m x 6 m room: four walls, a path along y = 0 from x = 1 to x = 8.
LineMap room() {
  LineMap m;
  m.features.push_back(feature(1, {5.0, -3.0, 0.0}, -5.0, 5.0));                    // bottom
  m.features.push_back(feature(2, {5.0, 3.0, 0.0}, -5.0, 5.0));                     // top
  m.features.push_back(feature(3, {0.0, 0.0, std::numbers::pi / 2.0}, -3.0, 3.0));  // left
  m.features.push_back(feature(7, {10.0, 0.0, std::numbers::pi / 2.0}, -3.0, 3.0));
  for (int i = 0; i < 8; ++i) {
    PathPose p;
    p.scan = static_cast<std::uint64_t>(10 + i);
    p.time = core::mono_from_ns(1'000'000'000LL * i + 17);
    p.estimate = {1.0 + i, 0.0, 0.0};
    p.odometry = {1.0 + i * 1.02, 0.05 * i, 0.01 * i};
    p.cov = Eigen::Matrix3d::Identity() * (1e-3 * (i + 1));
    p.cov(0, 2) = p.cov(2, 0) = 1e-5;
    m.path.push_back(p);
  }
  m.observations = 40;
  m.matched = 30;
  m.added = 4;
  m.rejected = 6;
  m.replaced = 2;
  return m;
}

LineMapMeta meta() {
  LineMapMeta m;
  m.source = "../shared/data/carmen/intel-corrected.log.gz";
  m.virtual_scan = "carmen";
  m.duration_s = 2650.87;
  m.scans = 910;
  m.notes = {{"noise", "sigma_xy 0.02 \"m\""}, {"ünïcode", "✓"}, {"noise", "again"}};
  return m;
}

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
    ++n;
  return n;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

template <class M>
bool same_matrix(const M& a, const M& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same(a.data()[i], b.data()[i])) return false;
  return true;
}

void expect_same(const LineMap& a, const LineMap& b) {
  ASSERT_EQ(a.features.size(), b.features.size());
  for (std::size_t i = 0; i < a.features.size(); ++i) {
    const MapFeature &x = a.features[i], &y = b.features[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_TRUE(same(x.frame.x, y.frame.x) && same(x.frame.y, y.frame.y) &&
                same(x.frame.yaw, y.frame.yaw) && same(x.s0, y.s0) && same(x.s1, y.s1))
        << "feature " << i;
    EXPECT_TRUE(same_matrix(x.cov, y.cov)) << "feature " << i;
    EXPECT_EQ(x.observations, y.observations);
  }
  ASSERT_EQ(a.path.size(), b.path.size());
  for (std::size_t i = 0; i < a.path.size(); ++i) {
    const PathPose &x = a.path[i], &y = b.path[i];
    EXPECT_EQ(x.scan, y.scan);
    EXPECT_EQ(x.time, y.time);
    const std::pair<Pose2, Pose2> poses[] = {{x.estimate, y.estimate}, {x.odometry, y.odometry}};
    for (const auto& [p, q] : poses)
      EXPECT_TRUE(same(p.x, q.x) && same(p.y, q.y) && same(p.yaw, q.yaw)) << "pose " << i;
    EXPECT_TRUE(same_matrix(x.cov, y.cov)) << "pose " << i;
  }
  EXPECT_EQ(a.observations, b.observations);
  EXPECT_EQ(a.matched, b.matched);
  EXPECT_EQ(a.added, b.added);
  EXPECT_EQ(a.rejected, b.rejected);
  EXPECT_EQ(a.replaced, b.replaced);
}

TEST(LineMapJson, RoundTripsEveryNumberBitExact) {
  LineMap m = room();
  m.features[0].frame.x = 0.1 + 0.2;  // 0.30000000000000004
  m.features[1].frame.yaw = std::nextafter(std::numbers::pi, 0.0);
  m.features[2].s0 = -0.0;
  m.features[2].cov(1, 1) = 1e-300;
  m.features[3].cov(0, 0) = std::numeric_limits<double>::quiet_NaN();
  m.features[3].id = std::numeric_limits<std::uint32_t>::max();
  m.path[0].time = core::mono_from_ns(std::numeric_limits<std::int64_t>::min());
  m.path[1].time = core::mono_from_ns(std::numeric_limits<std::int64_t>::max());
  m.path[2].scan = std::numeric_limits<std::uint64_t>::max();
  m.path[3].estimate.y = 123456.78901234567;
  m.observations = std::numeric_limits<std::uint64_t>::max();
  const std::string text = line_map_json(m, meta());
  const auto back = parse_line_map_json(text, "map.json");
  ASSERT_TRUE(back) << back.error().message;
  expect_same(m, back->map);
  EXPECT_EQ(back->meta.source, meta().source);
  EXPECT_EQ(back->meta.virtual_scan, "carmen");
  EXPECT_EQ(back->meta.duration_s, 2650.87);
  EXPECT_EQ(back->meta.scans, 910u);
  EXPECT_EQ(back->meta.notes, meta().notes);
  EXPECT_TRUE(std::signbit(back->map.features[2].s0));
  EXPECT_EQ(line_map_json(back->map, back->meta), text);  // and it writes the same text again

  // What other readers see: valid JSON with the derived endpoints and lengths in the world.
  const json j = json::parse(text);
  EXPECT_EQ(j["format"], "yawscan-line-map");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["counts"]["features"], 4);
  EXPECT_EQ(j["counts"]["path"], 8);
  EXPECT_NEAR(j["features"][3]["from"][0].get<double>(), 10.0, 1e-12);  // (10, -3) to (10, 3)
  EXPECT_NEAR(j["features"][3]["from"][1].get<double>(), -3.0, 1e-12);
  EXPECT_NEAR(j["features"][3]["to"][1].get<double>(), 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(j["features"][3]["length"].get<double>(), 6.0);
  EXPECT_TRUE(j["features"][3]["cov"][0].is_null());
  EXPECT_EQ(j["path"][4]["time_ns"], 4'000'000'017LL);
  EXPECT_EQ(j["path"][4]["cov"].size(), 9u);
  EXPECT_DOUBLE_EQ(j["path"][4]["cov"][2].get<double>(), 1e-5);  // row-major (0, 2)
}

TEST(LineMapJson, AnEmptyMapRoundTrips) {
  const std::string text = line_map_json({}, {});
  const auto back = parse_line_map_json(text, "e.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_TRUE(back->map.features.empty());
  EXPECT_TRUE(back->map.path.empty());
}

TEST(LineMapJson, AMapWrittenBeforeReplacementsWereCountedReadsAsNone) {
  json j = json::parse(line_map_json(room(), meta()));
  ASSERT_EQ(j["counts"]["replaced"], 2);
  j["counts"].erase("replaced");
  const auto back = parse_line_map_json(j.dump(), "old.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->map.replaced, 0u);
  EXPECT_EQ(back->map.rejected, 6u);
  j["counts"]["replaced"] = -1;
  const auto bad = parse_line_map_json(j.dump(), "bad.json");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("counts.replaced"), std::string::npos) << bad.error().message;
}

TEST(LineMapJson, ParserRefusesBadInputNamingTheKey) {
  const json good = json::parse(line_map_json(room(), meta()));
  const auto error_of = [](const std::string& text) {
    const auto r = parse_line_map_json(text, "m.json");
    EXPECT_FALSE(r);
    if (r) return std::string();
    EXPECT_EQ(r.error().code, core::ErrorCode::kParse);
    return r.error().message;
  };
  const auto edited = [&](auto&& edit) {
    json j = good;
    edit(j);
    return error_of(j.dump());
  };
  EXPECT_EQ(error_of("").substr(0, 17), "m.json: not JSON ");
  EXPECT_EQ(error_of(good.dump().substr(0, 300)).substr(0, 17), "m.json: not JSON ");  // cut
  EXPECT_EQ(error_of("[1, 2]"), "m.json: (top level): is array, expected an object");
  EXPECT_EQ(edited([](json& j) { j.erase("features"); }), "m.json: features: missing");
  EXPECT_EQ(edited([](json& j) { j["features"][2]["frame"]["yaw"] = "north"; }),
            "m.json: features[2].frame.yaw: is string, expected a number");
  EXPECT_EQ(edited([](json& j) { j["features"][0].erase("s1"); }),
            "m.json: features[0].s1: missing");
  EXPECT_EQ(edited([](json& j) { j["features"][1]["id"] = -4; }),
            "m.json: features[1].id: is negative");
  EXPECT_EQ(edited([](json& j) { j["features"][1]["id"] = 1.5; }),
            "m.json: features[1].id: is number, expected an integer");
  EXPECT_EQ(edited([](json& j) { j["features"][1]["cov"].push_back(0.0); }),
            "m.json: features[1].cov: has 5 elements, expected 4");
  EXPECT_EQ(edited([](json& j) { j["path"][3]["cov"][4] = true; }),
            "m.json: path[3].cov[4]: is boolean, expected a number");
  EXPECT_EQ(edited([](json& j) { j["path"][5].erase("odometry"); }),
            "m.json: path[5].odometry: missing");
  EXPECT_EQ(edited([](json& j) { j["path"][0]["time_ns"] = 18446744073709551615ULL; }),
            "m.json: path[0].time_ns: is out of the int64 range");
  EXPECT_EQ(edited([](json& j) { j["counts"]["features"] = 3; }),
            "m.json: counts.features: 3 but the file has 4 features");
  EXPECT_EQ(edited([](json& j) { j["version"] = 2; }),
            "m.json: version: 2 is not supported (this build reads 1)");
  EXPECT_EQ(edited([](json& j) { j["format"] = "geojson"; }),
            "m.json: format: 'geojson' is not yawscan-line-map");
  EXPECT_EQ(edited([](json& j) { j["meta"]["notes"] = json::array({"a"}); }),
            "m.json: meta.notes[0]: expected [\"key\", \"value\"]");
  EXPECT_EQ(edited([](json& j) { j["meta"]["scans"] = "many"; }),
            "m.json: meta.scans: is string, expected an integer");
  EXPECT_EQ(error_of(std::string(200, '[')).substr(0, 17), "m.json: not JSON ");
  // 1e999 is valid JSON but no double.
  std::string huge = good.dump();
  const std::size_t at = huge.find("\"s0\":") + 5;
  huge.replace(at, huge.find(',', at) - at, "1e999");
  const std::string overflow = error_of(huge);
  EXPECT_EQ(overflow.substr(0, 17), "m.json: not JSON ");
  EXPECT_NE(overflow.find("1e999"), std::string::npos) << overflow;
}

TEST(LineMapSvg, DrawsOneLinePerFeatureThePathsAndTheOverlay) {
  const LineMap m = room();
  Scan2 seen, unplaced;
  seen.index = 12;  // path[2]: at (3, 0)
  unplaced.index = 99;
  for (int i = 0; i < 5; ++i) {
    core::map2d::ScanPoint2 p;
    p.p = {0.5 * i, 2.0};
    seen.points.push_back(p);
    unplaced.points.push_back(p);
  }
  const std::vector<Scan2> overlay{seen, unplaced};
  const RenderOptions options;
  const std::string svg = line_map_svg(m, overlay, options);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(count(svg, "<line "), m.features.size());
  EXPECT_EQ(count(svg, "<polyline "), 2u);
  EXPECT_EQ(count(svg, "stroke-dasharray"), 1u);          // odometry
  EXPECT_EQ(count(svg, "r=\"1.2\""), 5u);                 // the placed scan only
  EXPECT_NE(svg.find(">1 m</text>"), std::string::npos);  // 12 m wide: 5 m is over a quarter
  const RenderSize size = line_map_render_size(m, overlay, options);
  // 10 m + 2 x 1 m margin wide, 6 m + 2 m high, at 50 px/m.
  EXPECT_EQ(size.width, 600);
  EXPECT_EQ(size.height, 400);
  EXPECT_NE(svg.find("width=\"600\" height=\"400\""), std::string::npos);

  RenderOptions thin;
  thin.svg_max_points = 2;  // every third of the 5 points
  EXPECT_EQ(count(line_map_svg(m, overlay, thin), "r=\"1.2\""), 2u);

  RenderOptions bare;
  bare.show_scans = bare.show_path = bare.show_odometry = false;
  const std::string plain = line_map_svg(m, overlay, bare);
  EXPECT_EQ(count(plain, "<line "), m.features.size());
  EXPECT_EQ(count(plain, "<polyline "), 0u);
  EXPECT_EQ(count(plain, "<circle"), 0u);
}

// The PNG decoded with libpng's simplified API into RGB.
struct Decoded {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  const std::uint8_t* at(int x, int y) const {
    return rgb.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                         static_cast<std::size_t>(x)) *
                            3;
  }
  bool dark(int x, int y) const { return at(x, y)[0] < 80 && at(x, y)[1] < 80 && at(x, y)[2] < 80; }
  bool white(int x, int y) const {
    return at(x, y)[0] == 255 && at(x, y)[1] == 255 && at(x, y)[2] == 255;
  }
};

Decoded decode(const std::vector<std::uint8_t>& png) {
  Decoded d;
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, png.data(), png.size())) {
    ADD_FAILURE() << "libpng: " << image.message;
    return d;
  }
  image.format = PNG_FORMAT_RGB;
  d.rgb.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, d.rgb.data(), 0, nullptr)) {
    ADD_FAILURE() << "libpng: " << image.message;
    return d;
  }
  d.width = static_cast<int>(image.width);
  d.height = static_cast<int>(image.height);
  return d;
}

std::uint32_t be32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) |
         (std::uint32_t{b[at + 2]} << 8) | std::uint32_t{b[at + 3]};
}

TEST(LineMapPng, DecodesBackWithSegmentsDarkBackgroundWhiteAndYUp) {
  const LineMap m = room();
  const RenderOptions options;
  const std::vector<std::uint8_t> png = line_map_png(m, {}, options);
  ASSERT_GT(png.size(), 33u);
  const std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  EXPECT_TRUE(std::equal(signature, signature + 8, png.begin()));
  EXPECT_EQ(std::string(png.begin() + 12, png.begin() + 16), "IHDR");
  EXPECT_EQ(be32(png, 16), 600u);  // width
  EXPECT_EQ(be32(png, 20), 400u);  // height
  EXPECT_EQ(png[24], 8);           // bits
  EXPECT_EQ(png[25], 2);           // RGB

  const Decoded d = decode(png);
  ASSERT_EQ(d.width, 600);
  ASSERT_EQ(d.height, 400);
  // World (x, y) -> pixel ((x + 1) * 50, (4 - y) * 50): the top wall y = 3 is at row 50, the
  // bottom one y = -3 at row 350; the left wall x = 0 at column 50.
  EXPECT_TRUE(d.dark(250, 50));
  EXPECT_TRUE(d.dark(250, 350));
  EXPECT_TRUE(d.dark(50, 200));
  EXPECT_TRUE(d.dark(550, 120));
  EXPECT_TRUE(d.white(250, 120));  // inside the room, off the path
  EXPECT_TRUE(d.white(590, 10));   // the top-right corner, outside the walls
  EXPECT_TRUE(d.white(10, 200));
  // The SLAM path y = 0 (row 200) is blue, from the start marker (green) to the end (red).
  const std::uint8_t* path = d.at(200, 200);
  EXPECT_GT(path[2], 150);
  EXPECT_LT(path[0], 100);
  const std::uint8_t* start = d.at(100, 200);
  EXPECT_GT(start[1], 120);
  EXPECT_LT(start[0], 60);
  const std::uint8_t* end = d.at(450, 200);
  EXPECT_GT(end[0], 150);
  EXPECT_LT(end[1], 60);

  // A feature moved up in the world is drawn higher in the picture.
  LineMap up = m;
  up.features[0].frame.y = -1.0;  // the bottom wall from y = -3 to y = -1: row 350 -> 250
  const Decoded u = decode(line_map_png(up, {}, options));
  ASSERT_EQ(u.height, 400);
  EXPECT_TRUE(u.dark(250, 250));
  EXPECT_TRUE(u.white(250, 350));
}

TEST(LineMapPng, OverlayPointsAreDrawnWhereTheirPathPosePutsThem) {
  const LineMap m = room();
  Scan2 s;
  s.index = 13;  // path[3]: (4, 0, 0)
  core::map2d::ScanPoint2 p;
  p.p = {1.0, 1.5};  // world (5, 1.5) -> pixel (300, 125)
  s.points.push_back(p);
  const std::vector<Scan2> overlay{s};
  const Decoded with = decode(line_map_png(m, overlay, {}));
  ASSERT_EQ(with.width, 600);
  const std::uint8_t* dot = with.at(300, 125);
  EXPECT_GT(dot[0], 200);
  EXPECT_LT(dot[1], 200);
  RenderOptions no_scans;
  no_scans.show_scans = false;
  EXPECT_TRUE(decode(line_map_png(m, overlay, no_scans)).white(300, 125));
}

TEST(LineMapPng, LargeMapsAreScaledDownToMaxPx) {
  LineMap m;
  m.features.push_back(feature(1, {0.0, 0.0, 0.0}, -500.0, 500.0));  // 1 km wide
  RenderOptions options;
  options.max_px = 500;
  const RenderSize size = line_map_render_size(m, {}, options);
  EXPECT_EQ(size.width, 500);
  EXPECT_LE(size.height, 500);
  EXPECT_NEAR(size.px_per_m, 500.0 / 1002.0, 1e-12);
  const Decoded d = decode(line_map_png(m, {}, options));
  EXPECT_EQ(d.width, 500);
  EXPECT_EQ(d.height, size.height);
  EXPECT_TRUE(d.dark(250, d.height / 2));
}

TEST(LineMapPng, EmptyAndNonFiniteMapsStillRender) {
  LineMap m;
  EXPECT_FALSE(line_map_png(m, {}, {}).empty());
  m.features.push_back(feature(1, {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}, 0, 1));
  m.features.push_back(feature(2, {1e300, 0.0, 0.0}, 0, 1));
  const Decoded d = decode(line_map_png(m, {}, {}));
  EXPECT_EQ(d.width, 150);  // 1 m + 2 x 1 m margin, nothing drawable
  EXPECT_EQ(count(line_map_svg(m, {}, {}), "<line "), 0u);
}

class LineMapFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("yawscan_line_map_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(LineMapFiles, WritesJsonSvgAndPngIntoANewDirectory) {
  const fs::path out = dir_ / "run" / "map2d";
  const auto written = write_line_map_files(out.string(), room(), {}, meta());
  ASSERT_TRUE(written) << written.error().message;
  EXPECT_EQ(*written,
            (std::vector<std::string>{(out / "map.json").string(), (out / "map.svg").string(),
                                      (out / "map.png").string()}));
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"map.json", "map.png", "map.svg"}));  // no temps

  const auto json_text = read_file((out / "map.json").string());
  ASSERT_TRUE(json_text);
  const auto back = parse_line_map_json(*json_text, "map.json");
  ASSERT_TRUE(back) << back.error().message;
  expect_same(room(), back->map);
  const auto png = read_file((out / "map.png").string());
  ASSERT_TRUE(png);
  EXPECT_EQ(decode(std::vector<std::uint8_t>(png->begin(), png->end())).width, 600);
}

TEST_F(LineMapFiles, ADirectoryThatCannotBeMadeIsAnErrorNamingIt) {
  fs::create_directories(dir_);
  ASSERT_TRUE(write_file_atomic((dir_ / "file").string(), "x"));
  const std::string bad = (dir_ / "file" / "sub").string();
  const auto written = write_line_map_files(bad, room(), {}, meta());
  ASSERT_FALSE(written);
  EXPECT_NE(written.error().message.find(bad), std::string::npos) << written.error().message;
}

}  // namespace
}  // namespace yawscan::drivers::map2d
