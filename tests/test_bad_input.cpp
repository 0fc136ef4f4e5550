// Bad data files and suites (issue 19, section 2): each is refused with one
// line naming the file (and line, field or value), never a signal, an
// "internal error" or a computation on zeros; `validate` finds them before a
// run. The bad files are built here, in ::testing::TempDir(). Also: featbench's
// PLY reader against PCL's on the shipped scans (bit-identical clouds). In a
// build without PCL, binary_compressed PCD is refused at its DATA line, and the
// suites naming PCL components get the one line saying so.
#include <gtest/gtest.h>

#include "harness/core/build_options.hpp"
#if FB_BUILT(PCL)
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#endif

#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <fstream>

#include "harness/app/builtin.hpp"
#include "datasets/cloud3d.hpp"
#include "datasets/images2d.hpp"
#include "harness/app/suite.hpp"
#include "test_parts.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

std::string temp_file(const std::string& name, const std::string& bytes) {
  const std::string p = ::testing::TempDir() + "badinput-" + name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

template <class I>
std::unique_ptr<I> make(const std::string& name, const json& params) {
  const Registry& r = builtin_registry();
  return r.create<I>(r.resolve(json{{"name", name}, {"params", params}}, Kind<I>::name, "$"));
}

// The message of the InputError f throws ("" if none; other exceptions fail the test).
template <class F>
std::string input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// ---- point clouds ----

// 500 points on a unit sphere (a Fibonacci lattice: distinct, deterministic).
std::vector<Eigen::Vector3d> sphere_points(int n = 500) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2 * i + 1.0) / n, r = std::sqrt(1 - z * z), a = 2.399963229728653 * i;
    p.emplace_back(r * std::cos(a), r * std::sin(a), z);
  }
  return p;
}

std::string ply_ascii(const std::vector<Eigen::Vector3d>& pts, const std::string& type = "float", double scale = 1) {
  std::ostringstream os;
  os.precision(17);
  os << "ply\nformat ascii 1.0\nelement vertex " << pts.size() << "\nproperty " << type << " x\nproperty " << type
     << " y\nproperty " << type << " z\nend_header\n";
  for (const auto& p : pts) os << p.x() * scale << " " << p.y() * scale << " " << p.z() * scale << "\n";
  return os.str();
}

const char* kPcdHeader =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 500\nHEIGHT 1\n"
    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 500\nDATA ";

std::string pcd_ascii(const std::vector<Eigen::Vector3d>& pts) {
  std::ostringstream os;
  os.precision(9);
  os << kPcdHeader << "ascii\n";
  for (const auto& p : pts)
    os << static_cast<float>(p.x()) << " " << static_cast<float>(p.y()) << " " << static_cast<float>(p.z()) << "\n";
  return os.str();
}

std::string float_bytes(const std::vector<Eigen::Vector3d>& pts) {
  std::string b;
  for (const auto& p : pts)
    for (int k = 0; k < 3; ++k) {
      const float f = static_cast<float>(p[k]);
      b.append(reinterpret_cast<const char*>(&f), 4);
    }
  return b;
}

// LZF as literal runs only (a control byte n < 32 copies the next n + 1 bytes):
// a valid stream for pcl::lzfDecompress, without PCL's compressor.
std::string lzf_literal(const std::string& raw) {
  std::string out;
  for (size_t i = 0; i < raw.size(); i += 32) {
    const size_t n = std::min<size_t>(32, raw.size() - i);
    out.push_back(static_cast<char>(n - 1));
    out.append(raw, i, n);
  }
  return out;
}

std::string pcd_compressed(const std::vector<Eigen::Vector3d>& pts) {
  std::string soa;  // binary_compressed stores each field for all points in turn
  for (int k = 0; k < 3; ++k)
    for (const auto& p : pts) {
      const float f = static_cast<float>(p[k]);
      soa.append(reinterpret_cast<const char*>(&f), 4);
    }
  const std::string c = lzf_literal(soa);
  const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(c.size()), static_cast<std::uint32_t>(soa.size())};
  return std::string(kPcdHeader) + "binary_compressed\n" + std::string(reinterpret_cast<const char*>(sizes), 8) + c;
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  if (p == std::string::npos) throw std::logic_error("fixture lacks " + from);
  return s.replace(p, from.size(), to);
}

struct BadCloud {
  std::string name, file, bytes;
  std::vector<std::string> expect;  // substrings of the message, besides the file name
};
void PrintTo(const BadCloud& c, std::ostream* os) { *os << c.name; }

// What a build without PCL says of any binary_compressed PCD, after the file
// name: at its DATA line, why.
const char* kNoLzf =
    ":11: binary_compressed PCD needs PCL's LZF decoder: featbench was built with FEATBENCH_WITH_PCL=OFF (save the "
    "cloud as binary or ascii PCD)";

std::vector<BadCloud> bad_clouds() {
  const auto pts = sphere_points();
  const std::string ply = ply_ascii(pts), pcd = pcd_ascii(pts);
  std::vector<Eigen::Vector3d> dup(50, pts[0]), twice(pts.begin(), pts.begin() + 100);
  twice.insert(twice.end(), pts.begin(), pts.begin() + 100);
  const std::string bin = std::string(kPcdHeader) + "binary\n" + float_bytes(pts);
  std::string zero_compressed = std::string(kPcdHeader) + "binary_compressed\n" + std::string(8, '\0');
  // The compressed ones: their data is never read without PCL.
  auto lzf = [](std::vector<std::string> e) {
    return FB_BUILT(PCL) ? e : std::vector<std::string>{std::string(".pcd") + kNoLzf};
  };
  return {
      {"one_point", "one.ply", ply_ascii({pts[0]}), {"fewer than 3 distinct points", "1 point(s)"}},
      {"two_points", "two.ply", ply_ascii({pts[0], pts[1]}), {"fewer than 3 distinct points", "2 point(s)"}},
      {"coinciding", "dup.ply", ply_ascii(dup), {"50 point(s), 1 distinct", "all points coincide"}},
      {"every_point_twice", "twice.ply", ply_ascii(twice), {"mesh resolution", "is 0", "exact duplicate"}},
      // 1e-30: float squared distances underflow to 0.
      {"tiny", "tiny.ply", ply_ascii(pts, "float", 1e-30), {"mesh resolution"}},
      {"small", "small.ply", ply_ascii(pts, "double", 1e-15), {"mesh resolution", "at least 1e-15"}},
      {"huge", "huge.ply", ply_ascii(pts, "float", 1e30), {"point 1", "beyond +-1e+15"}},
      {"beyond_float",
       "beyond.ply",
       ply_ascii(pts, "float", 1e39),
       {"ply:8", "property 'z' (float32): beyond float range"}},
      {"only_x",
       "onlyx.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n2\n3\n",
       {"no y, z property"}},
      {"garbage_body",
       "garbage.ply",
       replaced(ply, "end_header\n", "end_header\nabc def ghi\n"),
       {"ply:8", "'abc' for property 'x'", "not a number"}},
      {"binary_garbage",
       "garbage2.ply",
       replaced(ply_ascii(pts).substr(0, ply.find("end_header\n") + 11), "ascii", "binary_little_endian") +
           "\x01\x02garbage",
       {"500 vertex elements", "cannot hold them"}},
      {"short_line",
       "short.ply",
       replaced(ply, "end_header\n", "end_header\n1 2\n"),
       {"ply:8", "too few values", "'z'"}},
      {"long_line", "long.ply", replaced(ply, "end_header\n", "end_header\n1 2 3 4\n"), {"ply:8", "more values"}},
      {"truncated",
       "truncated.ply",
       ply.substr(0, ply.rfind('\n', ply.size() / 2) + 1),
       {"truncated: the data ends after", "of the 500 vertex elements"}},
      {"cut_mid_line", "cut.ply", ply.substr(0, ply.size() / 2), {"too few values"}},
      {"trailing_data", "trailing.ply", ply + "1 2 3\n", {"ply:508", "data after the last"}},
      {"unknown_type",
       "type.ply",
       replaced(ply, "property float y", "property quad y"),
       {"ply:5", "unknown property type 'quad'"}},
      {"no_end_header",
       "noend.ply",
       replaced(ply, "end_header\n", ""),
       {"ply:7", "unexpected PLY header line", "(data before end_header?)"}},
      {"partial_normals",
       "normals.ply",
       replaced(ply, "property float z\n", "property float z\nproperty float nx\n"),
       {"incomplete normals"}},
      {"pcd_only_xy",
       "xy.pcd",
       "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2\n3 4\n5 "
       "6\n",
       {"no z field"}},
      {"pcd_no_data",
       "nodata.pcd",
       replaced(pcd, "DATA ascii\n", ""),
       {"pcd:11", "unexpected PCD header line", "(data before a DATA line?)"}},
      {"pcd_no_data_at_all",
       "nodata2.pcd",
       std::string(kPcdHeader).substr(0, std::string(kPcdHeader).find("DATA ")),
       {"no DATA line"}},
      {"pcd_huge_width",
       "wide.pcd",
       replaced(replaced(bin, "WIDTH 500", "WIDTH 4000000000"), "POINTS 500", "POINTS 4000000000"),
       {"4000000000 points", "cannot hold them"}},
      {"pcd_negative_width",
       "neg.pcd",
       replaced(bin, "WIDTH 500", "WIDTH -5"),
       {"pcd:7", "WIDTH must be a non-negative integer, got '-5'"}},
      {"pcd_huge_height",
       "tall.pcd",
       replaced(replaced(bin, "HEIGHT 1", "HEIGHT 3000000000"), "POINTS 500", "POINTS 1500000000000"),
       {"1500000000000 points", "cannot hold them"}},
      {"pcd_points_mismatch",
       "mismatch.pcd",
       replaced(bin, "POINTS 500", "POINTS 400"),
       {"pcd:10", "differs from WIDTH x HEIGHT"}},
      {"pcd_odd_type", "odd.pcd", replaced(bin, "TYPE F F F", "TYPE F X F"), {"pcd:5", "field 'y' has TYPE 'X'"}},
      {"pcd_odd_size",
       "size3.pcd",
       replaced(bin, "SIZE 4 4 4", "SIZE 4 3 4"),
       {"pcd:5", "field 'y' has TYPE 'F' with SIZE 3"}},
      {"pcd_garbage",
       "garbage.pcd",
       replaced(pcd, "DATA ascii\n", "DATA ascii\nzzz qqq www\n"),
       {"pcd:12", "'zzz' for field 'x'"}},
      {"pcd_short_binary", "short.pcd", bin.substr(0, bin.size() - 6), {"cannot hold them"}},
      {"pcd_long_binary", "long.pcd", bin + "xx", {"6002 bytes", "need 6000"}},
      {"pcd_zero_compressed", "zero.pcd", zero_compressed, lzf({"binary_compressed data of size 0"})},
      {"pcd_compressed_beyond_file", "cbeyond.pcd",
       std::string(kPcdHeader) + "binary_compressed\n" + std::string("\xff\xff\x00\x00\x70\x17\x00\x00", 8) + "abc",
       lzf({"declares 65535 bytes", "truncated"})},
      {"pcd_compressed_corrupt", "ccorrupt.pcd",
       std::string(kPcdHeader) + "binary_compressed\n" + std::string("\x04\x00\x00\x00\x70\x17\x00\x00", 8) +
           "\x1f"
           "abc",
       lzf({"LZF decoding failed"})},
      {"unknown_extension", "cloud.xyz", "1 2 3\n", {"unknown point cloud format 'xyz'"}},
  };
}

class BadCloudFile : public ::testing::TestWithParam<BadCloud> {};

TEST_P(BadCloudFile, IsRefusedWithOneLineNamingTheFile) {
  const BadCloud& c = GetParam();
  const std::string path = temp_file(c.file, c.bytes);
  const std::string msg = input_error([&] {
    size_t dropped = 0;
    load_cloud_file(path, &dropped);
  });
  ASSERT_FALSE(msg.empty()) << c.name << " accepted";
  EXPECT_EQ(msg.rfind(path, 0), 0u) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  for (const auto& e : c.expect) EXPECT_NE(msg.find(e), std::string::npos) << "'" << e << "' not in: " << msg;
  // The dataset's check() (what `validate` and a run's start call) finds it too.
  const auto ds = make<CloudDataset>("opencv-doc-3d", {{"files", path}});
  EXPECT_EQ(input_error([&] { ds->check(); }), msg);
}

INSTANTIATE_TEST_SUITE_P(Files, BadCloudFile, ::testing::ValuesIn(bad_clouds()),
                         [](const auto& info) { return info.param.name; });

// The header check alone (no data read) catches what the header shows.
TEST(CloudFiles, HeaderCheckReadsCountsAndTypes) {
  const auto pts = sphere_points();
  if (FB_BUILT(PCL)) {
    const CloudFileInfo i = check_cloud_file(temp_file("hdr.pcd", pcd_compressed(pts)));
    EXPECT_EQ(i.format, "PCD binary_compressed");
    EXPECT_EQ(i.points, 500u);
    EXPECT_FALSE(i.has_normals);
  } else {
    const std::string path = temp_file("hdr.pcd", pcd_compressed(pts));
    EXPECT_EQ(input_error([&] { check_cloud_file(path); }), path + kNoLzf);
  }
  EXPECT_NE(input_error([&] {
              check_cloud_file(temp_file("hdr-odd.pcd", replaced(pcd_ascii(pts), "TYPE F F F", "TYPE F F Q")));
            }).find("field 'z' has TYPE 'Q'"),
            std::string::npos);
}

// Every encoding and coordinate type gives the same cloud: the float values
// of the points (doubles round to the nearest float, integers are exact).
TEST(CloudFiles, EveryEncodingAndTypeLoadsTheSamePoints) {
  const auto pts = sphere_points();
  std::vector<Eigen::Vector3f> expect;
  for (const auto& p : pts) expect.push_back(p.cast<float>());
  auto points_of = [](const std::string& name, const std::string& bytes) {
    size_t dropped = 9;
    const Cloud c = load_cloud_file(temp_file(name, bytes), &dropped);
    EXPECT_EQ(dropped, 0u) << name;
    return c.points;
  };
  std::string ply_double_le =
      "ply\nformat binary_little_endian 1.0\nelement vertex 500\nproperty double x\nproperty double y\n"
      "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  std::string ply_double_be = replaced(ply_double_le, "little", "big");
  for (const auto& p : pts)
    for (int k = 0; k < 3; ++k) {
      const double v = p[k];
      char b[8];
      std::memcpy(b, &v, 8);
      ply_double_le.append(b, 8);
      std::reverse(b, b + 8);
      ply_double_be.append(b, 8);
    }
  const std::string face = std::string("\x03", 1) + std::string("\x00\x00\x00\x00\x01\x00\x00\x00\x02\x00\x00\x00", 12);
  std::string face_be = std::string("\x03", 1) + std::string("\x00\x00\x00\x00\x00\x00\x00\x01\x00\x00\x00\x02", 12);
  EXPECT_EQ(points_of("f.ply", ply_ascii(pts)), expect);
  EXPECT_EQ(points_of("d.ply", ply_ascii(pts, "double")), expect);  // PCL's reader mapped these to (0, 0, 0)
  EXPECT_EQ(points_of("dle.ply", ply_double_le + face), expect);
  EXPECT_EQ(points_of("dbe.ply", ply_double_be + face_be), expect);
  EXPECT_EQ(points_of("a.pcd", pcd_ascii(pts)), expect);
  EXPECT_EQ(points_of("b.pcd", std::string(kPcdHeader) + "binary\n" + float_bytes(pts)), expect);
  if (FB_BUILT(PCL)) EXPECT_EQ(points_of("c.pcd", pcd_compressed(pts)), expect);
  // A face element truncated in a binary PLY is refused, not ignored.
  EXPECT_NE(input_error([&] { points_of("dle-trunc.ply", ply_double_le + face.substr(0, 7)); }).find("truncated"),
            std::string::npos);
  // Integer coordinates (uchar) are exact.
  std::string u =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty uchar x\nproperty uchar y\nproperty uchar z\nend_header\n"
      "0 0 0\n255 0 0\n0 255 0\n0 0 7\n";
  const auto up = points_of("u.ply", u);
  ASSERT_EQ(up.size(), 4u);
  EXPECT_EQ(up[1], Eigen::Vector3f(255, 0, 0));
  EXPECT_EQ(up[3], Eigen::Vector3f(0, 0, 7));
  EXPECT_NE(input_error([&] { points_of("u256.ply", replaced(u, "0 0 7", "0 0 256")); }).find("out of range for uint8"),
            std::string::npos);
}

// Clouds near the limits load: 3 distinct points, mesh resolutions 1.6e-13 and
// 1.6e14 (the sphere scaled by 1e-12 and 1e15). Measured while choosing the
// limits: repeatability3d, matching3d and recognition3d ran every case on such
// clouds (3 points; 1e-12 and 1e15 scales with the same ISS keypoint count as
// at unit scale).
TEST(CloudFiles, CloudsAtTheLimitsAreAccepted) {
  const auto pts = sphere_points();
  size_t d = 0;
  const Cloud three = load_cloud_file(temp_file("three.ply", ply_ascii({pts[0], pts[1], pts[2]})), &d);
  EXPECT_EQ(three.size(), 3u);
  for (double scale : {1e-12, 1e15}) {
    const Cloud c = load_cloud_file(temp_file("scaled.ply", ply_ascii(pts, "double", scale)), &d);
    const double mr = check_cloud(c, "x");
    EXPECT_NEAR(mr / scale, mesh_resolution(load_cloud_file(temp_file("unit.ply", ply_ascii(pts)), &d)), 1e-6);
  }
  EXPECT_NE(input_error([&] {
              make<CloudDataset>("opencv-doc-3d", {{"files", "viz/data/bunny.ply"}, {"max_points", 2}});
            }).find("$.params.max_points"),
            std::string::npos);
}

// featbench's reader against PCL's PLYReader (the loader before issue 19) on
// the shipped scans: the same points and normals, bit for bit.
TEST(CloudFiles, ShippedScansReadAsPclReadsThem) {
  FBTEST_REQUIRE(PCL);
#if FB_BUILT(PCL)
  for (const char* f : {"viz/data/bunny.ply", "surface_matching/data/parasaurolophus_6700.ply",
                        "surface_matching/data/rs1_normals.ply"}) {
    const std::string path = opencv_doc_dir() + "/" + f;
    pcl::PCLPointCloud2 blob;
    pcl::PLYReader reader;
    ASSERT_GE(reader.read(path, blob), 0) << f;
    size_t dropped = 0;
    const Cloud c = load_cloud_file(path, &dropped);
    EXPECT_EQ(dropped, 0u);
    bool has_n = false;
    for (const auto& fl : blob.fields) has_n |= fl.name == "normal_x";
    ASSERT_EQ(c.has_normals(), has_n) << f;
    pcl::PointCloud<pcl::PointNormal> pc;
    pcl::fromPCLPointCloud2(blob, pc);
    ASSERT_EQ(pc.size(), c.size()) << f;
    size_t differ = 0;
    for (size_t i = 0; i < c.size(); ++i) {
      differ += c.points[i] != Eigen::Vector3f(pc[i].x, pc[i].y, pc[i].z);
      if (has_n) differ += c.normals[i] != Eigen::Vector3f(pc[i].normal_x, pc[i].normal_y, pc[i].normal_z);
    }
    EXPECT_EQ(differ, 0u) << f;
  }
#endif
}

// ---- images ----

cv::Mat test_image(cv::Size s) {
  cv::Mat m(s, CV_8UC3);
  cv::randu(m, 0, 256);
  return m;
}

std::string png_bytes(const cv::Mat& m) {
  std::vector<unsigned char> b;
  cv::imencode(".png", m, b);
  return std::string(b.begin(), b.end());
}

TEST(ImageFiles, TruncatedOrCorruptFilesAreRefused) {
  const std::string jpg = read_all(opencv_doc_dir() + "/data/leuvenA.jpg");
  ASSERT_GT(jpg.size(), 10000u);
  // 69% of the bytes missing: OpenCV decodes it (libjpeg warns on stderr, grey rows).
  const std::string cut = temp_file("cut.jpg", jpg.substr(0, jpg.size() * 31 / 100));
  ASSERT_FALSE(cv::imread(cut).empty());
  std::string m = input_error([&] { read_image(cut); });
  EXPECT_EQ(m.rfind(cut + ": truncated JPEG", 0), 0u) << m;
  EXPECT_NE(input_error([&] {
              read_image(temp_file("cut2.jpg", jpg.substr(0, jpg.size() - 2)));
            }).find("truncated JPEG"),
            std::string::npos);
  // Bytes after the end-of-image marker are not the image's: accepted.
  const cv::Mat whole = read_image(temp_file("tail.jpg", jpg + "trailing bytes"));
  EXPECT_EQ(whole.size(), cv::imread(opencv_doc_dir() + "/data/leuvenA.jpg").size());
  // A corrupt marker.
  std::string bad = jpg;
  const size_t app0_len = (static_cast<unsigned char>(jpg[4]) << 8) | static_cast<unsigned char>(jpg[5]);
  bad[4 + app0_len] = 0x00;  // the FF of the marker after the first segment
  EXPECT_NE(input_error([&] { read_image(temp_file("marker.jpg", bad)); }).find("corrupt JPEG"), std::string::npos);
  const std::string png = png_bytes(test_image({200, 150}));
  EXPECT_NE(input_error([&] { read_image(temp_file("cut.png", png.substr(0, png.size() / 2))); }).find("truncated PNG"),
            std::string::npos);
  EXPECT_NE(input_error([&] {
              read_image(temp_file("cut2.png", png.substr(0, png.size() - 4)));
            }).find("truncated PNG"),
            std::string::npos);
  EXPECT_NE(input_error([&] { read_image(temp_file("text.jpg", "hello")); }).find("cannot decode image"),
            std::string::npos);
  EXPECT_NE(input_error([&] { read_image(temp_file("empty.png", "")); }).find("cannot decode image"),
            std::string::npos);
  const ImageHeader h = check_image_file(temp_file("ok.png", png));
  EXPECT_EQ(h.format, "PNG");
  EXPECT_EQ(cv::Size(h.width, h.height), cv::Size(200, 150));
  const ImageHeader hj = check_image_file(opencv_doc_dir() + "/data/leuvenA.jpg");
  EXPECT_EQ(cv::Size(hj.width, hj.height), whole.size());
  // The opencv-doc dataset's check() reads the same structure.
  const auto ds = make<ImageDataset>("opencv-doc", {{"images", cut}});
  EXPECT_NE(input_error([&] { ds->check(); }).find("truncated JPEG"), std::string::npos);
}

TEST(ImageFiles, ImagesBelowTheMinimumSizeAreRefusedByCheckAndLoad) {
  struct Case {
    cv::Size size;
    int max_side;
    std::string expect;
  };
  for (const Case& c : std::vector<Case>{{{1, 1}, 640, "image is 1x1; images must be at least 32x32 px"},
                                         {{1, 1000}, 0, "image is 1x1000; images must be"},
                                         {{2, 2}, 640, "image is 2x2;"},
                                         {{3, 5000}, 800, "image is 3x5000, 0x800 after max_side 800;"},
                                         {{40, 1000}, 800, "image is 40x1000, 32x800 after max_side 800"},
                                         {{100, 100}, 31, "100x100, 31x31 after max_side 31"}}) {
    const std::string p =
        temp_file("small" + std::to_string(c.size.width) + "x" + std::to_string(c.size.height) + ".png",
                  png_bytes(test_image(c.size)));
    const auto ds = make<ImageDataset>("opencv-doc", {{"images", p}, {"max_side", c.max_side}});
    const std::string m = input_error([&] { ds->check(); });
    if (c.expect.find("32x800") != std::string::npos) {
      EXPECT_EQ(m, "") << "40x1000 scales to 32x800: at the minimum";
      EXPECT_EQ(ds->load(1).at(0).image.size(), cv::Size(32, 800));
      continue;
    }
    EXPECT_EQ(m.rfind(p + ": ", 0), 0u) << m;
    EXPECT_NE(m.find(c.expect), std::string::npos) << m;
    EXPECT_EQ(input_error([&] { ds->load(1); }), m);  // not cv::resize's assertion
  }
  EXPECT_EQ(scaled_size({3, 5000}, 800), cv::Size(0, 800));
  EXPECT_EQ(scaled_size({3000, 2000}, 0), cv::Size(3000, 2000));
}

// ---- suites ----

std::string suite_error(const std::string& text) {
  return input_error([&] { parse_suite(text, "s.json", builtin_registry()); });
}

const char* kSuite = R"({"name": "t", "tasks": [{"task": "repeatability2d", "detectors": ["harris"],
  "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 160, "height": 120}},
  "transforms": [{"name": "rotation", "levels": [10, 20]}]}]})";

TEST(BadSuites, NumbersBeyondDoubleRangeAreLocated) {
  EXPECT_EQ(suite_error(replaced(kSuite, "[10, 20]", "[10, 1e400]")),
            "s.json: line 3, column 54: number 1e400 is out of range (beyond +-1.8e308)");
  EXPECT_EQ(suite_error(replaced(kSuite, "\"name\": \"t\"", "\"seed\": -1e400")),
            "s.json: line 1, column 10: number -1e400 is out of range (beyond +-1.8e308)");
}

TEST(BadSuites, MalformedJsonIsLocatedOnce) {
  // nlohmann's own prefix ("[json.exception.parse_error.101] parse error at line 1, column 40: ") is dropped.
  EXPECT_EQ(suite_error("{\"tasks\": [ {\"task\": \"repeatability2d\",, }]}"),
            "s.json: line 1, column 40: malformed JSON: syntax error while parsing object key - unexpected ','; "
            "expected string literal");
  EXPECT_EQ(suite_error("{\"tasks\": [\n  3,\n  \"\x01\"]}"),
            "s.json: line 3, column 4: malformed JSON: syntax error while parsing value - invalid string: control "
            "character U+0001 (SOH) must be escaped to \\u0001; last read: '\"<U+0001>'");
}

TEST(BadSuites, NonStringNamesAreRefused) {
  EXPECT_EQ(suite_error(replaced(kSuite, "\"name\": \"t\"", "\"name\": 5")),
            "s.json: $.name: expected a string, got 5");
  EXPECT_EQ(suite_error(replaced(kSuite, "\"name\": \"t\"", "\"name\": [\"t\"]")),
            "s.json: $.name: expected a string, got [\"t\"]");
  EXPECT_EQ(suite_error(replaced(kSuite, "\"name\": \"t\"", "\"description\": {}")),
            "s.json: $.description: expected a string, got {}");
  EXPECT_EQ(suite_error(replaced(kSuite, "\"repeatability2d\"", "7")),
            "s.json: $.tasks[0].task: expected a string, got 7");
  EXPECT_EQ(suite_error(replaced(kSuite, "\"harris\"", "{\"name\": null}")),
            "s.json: $.tasks[0].detectors[0].name: expected a string, got null");
  EXPECT_EQ(suite_error(replaced(kSuite, "\"synthetic2d\"", "true")),
            "s.json: $.tasks[0].dataset.name: expected a string, got true");
}

TEST(BadSuites, DeepNestingIsRefusedBeforeAnythingRecurses) {
  // 200000 levels overflowed the stack (SIGSEGV) in dump() and the checks.
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  EXPECT_EQ(suite_error(replaced(kSuite, "\"name\": \"t\"", "\"seed\": " + deep)),
            "s.json: line 1, column 73: JSON nested deeper than 64 levels");
  EXPECT_EQ(suite_error("{\"tasks\": [{\"task\": \"repeatability2d\", \"x\": " + deep + "}]}"),
            "s.json: line 1, column 106: JSON nested deeper than 64 levels");
  // Brackets inside strings are text, and 64 levels are allowed.
  const std::string d64 = std::string(63, '[') + std::string(63, ']');  // 64 with the suite's {
  const std::string m =
      suite_error(replaced(kSuite, "\"name\": \"t\"", "\"name\": \"[[[[\\\"[[[[\", \"seed\": " + d64));
  EXPECT_NE(m.find("$.seed: expected a non-negative integer"), std::string::npos) << m;
}

TEST(BadSuites, LevelListsAreCheckedInNLogNAndCapped) {
  auto levels = [](int n, bool dup) {
    std::string l = "[";
    for (int i = 0; i < n; ++i) l += (i ? ", " : "") + std::to_string(-90 + 0.1 * i);
    if (dup) l += ", -90";
    return l + "]";
  };
  const Suite s = parse_suite(replaced(kSuite, "[10, 20]", levels(1000, false)), "s.json", builtin_registry());
  EXPECT_EQ(s.case_count(), 1000u);
  EXPECT_EQ(suite_error(replaced(kSuite, "[10, 20]", levels(999, true))),
            "s.json: $.tasks[0].transforms[0].levels[999]: level -90 is listed twice");
  EXPECT_EQ(suite_error(replaced(kSuite, "[10, 20]", "[0, -0.0]")),
            "s.json: $.tasks[0].transforms[0].levels[1]: level -0.0 is listed twice");
  EXPECT_EQ(suite_error(replaced(kSuite, "[10, 20]", levels(1001, false))),
            "s.json: $.tasks[0].transforms[0].levels: 1001 levels; at most 1000 per transform");
}

// ---- the command line: validate finds bad data before a run ----

// Suites that validate must finish in bounded memory and time: what is over
// the documented limits (harness/core/footprint.hpp) is refused unless the suite
// says "allow_large": true; the shipped suites are all within them.
TEST(BadSuites, WorkBeyondTheLimitsNeedsAllowLarge) {
  struct Case {
    std::string task, expect;
    std::string part;  // the optional part its components need ("": none); without it, the one line saying so
  };
  const std::vector<Case> cases = {
      {R"({"task": "repeatability2d", "detectors": ["harris"], "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 8192, "height": 8192}}, "transforms": [{"name": "rotation", "levels": [10]}]})",
       "s.json: $.tasks[0]: its largest image has 67.1 M pixels, over the limit of 16.8 M pixels (4096 x 4096)"},
      {R"({"task": "repeatability3d", "detectors": ["iss3d.pcl"], "dataset": {"name": "shapes3d", "params": {"shapes": "box", "points": 5000000}}, "transforms": [{"name": "rigid", "levels": [30]}]})",
       "s.json: $.tasks[0]: its largest cloud has 5.0 M points, over the limit of 2.0 M points", "pcl"},
      {R"({"task": "places", "recognizers": ["place-votes"], "filters": ["hmm"], "dataset": {"name": "synthetic-places", "params": {"route_length": 1000000, "test_routes": 1, "training_routes": 0}}})",
       "s.json: $.tasks[0]: its world has 1.0 M frames, over the limit of 20000 frames"},
      {R"({"task": "classification3d", "dataset": {"name": "simulated-scans", "params": {"size": "large", "train_scenes": 4, "test_scenes": 4}}})",
       "s.json: $.tasks[0]: its scenes have up to 9.2 M polygons, over the limit of 3.0 M polygons", "cgal"},
      {R"({"task": "repeatability2d", "detectors": ["harris"], "dataset": {"name": "synthetic2d", "params": {"count": 1000, "width": 4096, "height": 4096}}, "transforms": [{"name": "rotation", "levels": [10]}]})",
       "s.json: $.tasks[0]: it would hold about 78.1 GiB at once, over the limit of 8 GiB"},
  };
  for (const auto& c : cases) {
    const std::string suite = R"({"tasks": [)" + c.task + "]}";
    if (!c.part.empty() && !fbtest::part_built(c.part)) {
      const std::string m = suite_error(suite);
      EXPECT_NE(m.find("' needs featbench built with FEATBENCH_WITH_"), std::string::npos) << m;
      continue;
    }
    EXPECT_EQ(suite_error(suite), c.expect + " (set \"allow_large\": true in the suite to run it anyway)");
    EXPECT_NO_THROW(parse_suite(R"({"allow_large": true, "tasks": [)" + c.task + "]}", "s.json", builtin_registry()))
        << c.task;
  }
  EXPECT_EQ(suite_error(R"({"allow_large": 1, "tasks": [)" + cases[0].task + "]}"),
            "s.json: $.allow_large: expected true or false, got 1");
  // The shipped suites: each task says what it "requires"; a suite of one
  // part only is refused by a build without it (nothing would run).
  for (const auto& [f, part] : std::vector<std::pair<std::string, std::string>>{{"default.json", ""},
                                                                                {"ci.json", ""},
                                                                                {"determinism.json", ""},
                                                                                {"3d-large.json", "pcl"},
                                                                                {"classification3d.json", "cgal"}}) {
    // A copy: a lambda may not capture a structured binding in C++17 (clang refuses it).
    const std::string file = std::string(FB_SOURCE_DIR) + "/suites/" + f;
    const std::string m = input_error([&] { load_suite_file(file, builtin_registry()); });
    if (part.empty() || fbtest::part_built(part)) EXPECT_EQ(m, "") << f;
    else EXPECT_NE(m.find("$.tasks: every task is skipped (requires " + part + ": "), std::string::npos) << m;
  }
}

// "../" in a relative data path would read outside the data root: refused;
// an absolute path is the explicit way to read elsewhere.
TEST(BadSuites, RelativeDataPathsStayUnderTheDataRoot) {
  for (const char* ds : {R"({"name": "opencv-doc", "params": {"images": "../../../../etc/passwd"}})",
                         R"({"name": "opencv-doc", "params": {"images": "graf1.png, sub/../../x.png"}})"}) {
    const std::string suite =
        std::string(R"({"tasks": [{"task": "repeatability2d", "detectors": ["harris"], "dataset": )") + ds +
        R"(, "transforms": [{"name": "rotation", "levels": [10]}]}]})";
    const std::string m = input_error([&] {
      Suite s = parse_suite(suite, "s.json", builtin_registry());
      for (auto& t : s.tasks) t.plan->check_data();
    });
    EXPECT_NE(m.find("a relative data path must stay under"), std::string::npos) << m;
  }
  const std::string cloud = input_error([&] {
    Suite s = parse_suite(R"({"tasks": [{"task": "repeatability3d", "detectors": ["iss3d.pcl"],
      "dataset": {"name": "opencv-doc-3d", "params": {"files": "viz/../../../x.ply"}}, "transforms": [{"name": "rigid", "levels": [10]}]}]})",
                          "s.json", builtin_registry());
    for (auto& t : s.tasks) t.plan->check_data();
  });
  if (FB_BUILT(PCL)) EXPECT_NE(cloud.find("a relative data path must stay under"), std::string::npos) << cloud;
  else
    EXPECT_NE(cloud.find("'iss3d.pcl' needs featbench built with FEATBENCH_WITH_PCL=ON"), std::string::npos) << cloud;
}

TEST(BadInputCli, ValidateAndRunRefuseBadDataFilesBeforeAnyCase) {
  const auto pts = sphere_points();
  const std::string cloud = temp_file("cli-dup.ply", ply_ascii(std::vector<Eigen::Vector3d>(20, pts[3])));
  const std::string image = temp_file("cli-cut.jpg", read_all(opencv_doc_dir() + "/data/leuvenA.jpg").substr(0, 30000));
  const std::string s3 =
      temp_file("cli-3d.json", R"({"tasks": [{"task": "repeatability3d", "detectors": ["iss3d.pcl"],
    "dataset": {"name": "opencv-doc-3d", "params": {"files": ")" +
                                   cloud + R"("}}, "transforms": [{"name": "rigid", "levels": [10]}]}]})");
  const std::string s2 =
      temp_file("cli-2d.json",
                replaced(kSuite, R"({"name": "synthetic2d", "params": {"count": 1, "width": 160, "height": 120}})",
                         R"({"name": "opencv-doc", "params": {"images": ")" + image + R"("}})"));
  const std::string report = ::testing::TempDir() + "badinput-never.json";
  for (const auto& [suite, file, what] :
       {std::tuple<std::string, std::string, std::string>{s3, cloud, "all points coincide"},
        {s2, image, "truncated JPEG"}}) {
    if (suite == s3 && !FB_BUILT(PCL)) {  // iss3d.pcl: refused before the data is looked at
      std::string out;
      EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " validate " + suite, &out), 2) << out;
      EXPECT_NE(out.find("'iss3d.pcl' needs featbench built with FEATBENCH_WITH_PCL=ON"), std::string::npos) << out;
      continue;
    }
    std::string out;
    EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " validate " + suite, &out), 2) << out;
    EXPECT_EQ(out.rfind("featbench: error: " + file + ": ", 0), 0u) << out;
    EXPECT_NE(out.find(what), std::string::npos) << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    std::remove(report.c_str());
    EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " run " + suite + " --quiet --out " + report, &out), 2) << out;
    EXPECT_NE(out.find(what), std::string::npos) << out;
    EXPECT_FALSE(std::ifstream(report).good());
  }
}

}  // namespace
