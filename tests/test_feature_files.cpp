// Features computed elsewhere, read from files (detectors/feature_io.hpp):
// every format round-trips through featbench's writers; files that NumPy
// itself wrote (python3 -c "import numpy; numpy.savez_compressed(...)", the
// reference for the .npy/.npz readers) read as the values numpy was given;
// every malformed file gives one line naming the file, the line or array and
// the problem. The features.file components find each input's file, give
// affine regions, pair descriptors with the file's keypoints and map 3D
// coordinates to the cloud. End to end: features written for the images
// `featbench export-images` writes score exactly as the detector that
// computed them. Fixtures are written here, never downloaded.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <string>

#include "datasets/cloud3d.hpp"
#include "datasets/images2d.hpp"
#include "descriptors/descriptor2d.hpp"
#include "descriptors/descriptor3d.hpp"
#include "detectors/feature_io.hpp"
#include "harness/app/builtin.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "harness/core/errors.hpp"
#include "test_parts.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

std::string tmp(const std::string& name) { return ::testing::TempDir() + "/featfiles-" + name; }

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// The call throws InputError whose message is one line naming `path` and containing `what`.
void expect_input_error(const std::function<void()>& call, const std::string& path, const std::string& what) {
  try {
    call();
    ADD_FAILURE() << "no error; expected: " << what;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << "not one line: " << m;
  }
}

// Debian's interpreter, which python3-numpy is installed for (a python3
// earlier on PATH, pyenv's say, may lack it).
std::string python3() { return std::ifstream("/usr/bin/python3").good() ? "/usr/bin/python3" : "python3"; }

bool have_numpy() { return fbtest::run_shell(python3() + " -c 'import numpy'") == 0; }

// Runs a Python snippet with numpy imported as np (the file paths are passed in the snippet).
void python(const std::string& code) {
  std::string log;
  const std::string script = tmp(std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".py");
  write_text(script, "import numpy as np\n" + code + "\n");
  ASSERT_EQ(fbtest::run_shell(python3() + " " + script, &log), 0) << log;
}

Features2D sample2d(int n, bool shapes, int desc_type) {
  Features2D f;
  for (int i = 0; i < n; ++i) {
    cv::KeyPoint k(10.25f + 7.125f * i, 20.5f + 3.3f * i, 4.0f + i, i % 2 ? 33.5f : -1.f, 0.1f * i, i % 3, i);
    f.regions.keypoints.push_back(k);
    if (shapes) f.regions.shapes.push_back({0.04f + 0.001f * i, 0.005f * (i % 3), 0.02f + 0.002f * i});
  }
  if (desc_type >= 0) {
    f.descriptors.create(n, 5, desc_type);
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < 5; ++c) {
        if (desc_type == CV_8U) f.descriptors.at<uchar>(i, c) = static_cast<uchar>(37 * i + 11 * c);
        else f.descriptors.at<float>(i, c) = 0.5f * i - 0.25f * c + 1e-3f;
      }
  }
  return f;
}

double equal_area_diameter(const AffineShape& s) {
  return 2.0 / std::sqrt(std::sqrt(double(s.a) * s.c - double(s.b) * s.b));
}

}  // namespace

// ---------------------------------------------------------------- round trips

TEST(FeatureFiles, OxfordRoundTripKeepsRegionsAndDescriptors) {
  const Features2D f = sample2d(6, true, CV_32F);
  const std::string p = tmp("rt.haraff");
  write_features2d(p, f, FeatureFormat::Oxford);
  const Features2D g = read_features2d(p);  // by extension
  ASSERT_EQ(g.regions.keypoints.size(), 6u);
  ASSERT_EQ(g.regions.shapes.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    // %.9g round-trips a float exactly.
    EXPECT_EQ(g.regions.keypoints[i].pt, f.regions.keypoints[i].pt);
    EXPECT_EQ(g.regions.shapes[i].a, f.regions.shapes[i].a);
    EXPECT_EQ(g.regions.shapes[i].b, f.regions.shapes[i].b);
    EXPECT_EQ(g.regions.shapes[i].c, f.regions.shapes[i].c);
    // size: the diameter of the circle of the ellipse's area; no orientation, no response.
    EXPECT_NEAR(g.regions.keypoints[i].size, equal_area_diameter(f.regions.shapes[i]), 1e-4);
    EXPECT_EQ(g.regions.keypoints[i].angle, -1.f);
  }
  ASSERT_EQ(g.descriptors.type(), CV_32F);
  EXPECT_EQ(cv::norm(g.descriptors, f.descriptors, cv::NORM_INF), 0.0);
}

TEST(FeatureFiles, OxfordWithoutShapesWritesCirclesOfTheKeypointSize) {
  Features2D f = sample2d(4, false, -1);
  const std::string p = tmp("circles.aff");
  write_features2d(p, f, FeatureFormat::Oxford);
  const Features2D g = read_features2d(p);
  ASSERT_EQ(g.regions.shapes.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(g.regions.keypoints[i].size, f.regions.keypoints[i].size, 1e-5 * f.regions.keypoints[i].size);
    EXPECT_EQ(g.regions.shapes[i].b, 0.f);
    EXPECT_EQ(g.regions.shapes[i].a, g.regions.shapes[i].c);
  }
  EXPECT_TRUE(g.descriptors.empty());
  EXPECT_EQ(fbtest::slurp(p).substr(0, 4), "0\n4\n");
}

// The VGG detectors' own header: "1.0" (or 0) and five values a row, as
// vlbenchmarks' readFramesFile.m reads them. Coordinates are read as written
// (0-based, pixel centres at integers: vlbenchmarks writes MATLAB's
// coordinates minus 1). The ellipse x^2/25 + y^2/4 = 1 has semi-axes 5 and 2:
// the circle of its area has radius sqrt(10).
TEST(FeatureFiles, OxfordVggHeaderOneMeansNoDescriptor) {
  const std::string p = tmp("vgg.mser");
  write_text(p, "1.0\n2\n100.5 200 0.04 0 0.25\n0 0 1 0.5 1\n");
  const Features2D g = read_features2d(p);
  ASSERT_EQ(g.regions.keypoints.size(), 2u);
  EXPECT_TRUE(g.descriptors.empty());
  EXPECT_EQ(g.regions.keypoints[0].pt, cv::Point2f(100.5f, 200.f));
  EXPECT_NEAR(g.regions.keypoints[0].size, 2 * std::sqrt(10.0), 1e-5);
  EXPECT_EQ(g.regions.keypoints[1].pt, cv::Point2f(0.f, 0.f));
  write_text(p, "0\n1\n1 2 1 0 1\n");
  EXPECT_EQ(read_features2d(p).regions.keypoints.size(), 1u);
  // Dimension 1 with a value: a one-dimensional descriptor.
  write_text(p, "1\n2\n1 2 1 0 1 7\n3 4 1 0 1 8\n");
  const Features2D h = read_features2d(p);
  ASSERT_EQ(h.descriptors.cols, 1);
  EXPECT_EQ(h.descriptors.at<float>(1, 0), 8.f);
}

TEST(FeatureFiles, OpenCvRoundTripKeepsEveryKeypointField) {
  for (const char* ext : {"yml", "json", "xml", "yaml.gz"})
    for (int type : {CV_32F, CV_8U}) {
      const Features2D f = sample2d(5, false, type);
      const std::string p = tmp(std::string("rt.") + ext);
      write_features2d(p, f, FeatureFormat::OpenCV);
      const Features2D g = read_features2d(p);
      ASSERT_EQ(g.regions.keypoints.size(), 5u) << ext;
      for (size_t i = 0; i < 5; ++i) {
        const cv::KeyPoint &a = f.regions.keypoints[i], &b = g.regions.keypoints[i];
        EXPECT_EQ(a.pt, b.pt) << ext;
        EXPECT_EQ(a.size, b.size);
        EXPECT_EQ(a.angle, b.angle);
        EXPECT_EQ(a.response, b.response);
        EXPECT_EQ(a.octave, b.octave);
        EXPECT_EQ(a.class_id, b.class_id);
      }
      EXPECT_TRUE(g.regions.shapes.empty());
      ASSERT_EQ(g.descriptors.type(), type) << ext;
      EXPECT_EQ(cv::norm(g.descriptors, f.descriptors, cv::NORM_INF), 0.0);
    }
}

TEST(FeatureFiles, OpenCvReadsTheFlatLayoutAndAKeypointMatrix) {
  const std::string p = tmp("flat.yml");
  // OpenCV 2.x's layout: seven numbers a keypoint in one sequence.
  write_text(p, "%YAML:1.0\n---\nkeypoints: [ 1.5, 2.5, 8., -1., 0.25, 0, -1, 3., 4., 6., 90., 1., 1, 2 ]\n");
  const Features2D f = read_features2d(p);
  ASSERT_EQ(f.regions.keypoints.size(), 2u);
  EXPECT_EQ(f.regions.keypoints[1].pt, cv::Point2f(3.f, 4.f));
  EXPECT_EQ(f.regions.keypoints[1].angle, 90.f);
  // A matrix (what Python's cv2.FileStorage.write("keypoints", array) gives): the NumPy columns.
  write_text(p, "%YAML:1.0\n---\nkeypoints: !!opencv-matrix\n   rows: 2\n   cols: 3\n   dt: f\n"
                "   data: [ 1., 2., 5., 3., 4., 9. ]\n");
  const Features2D g = read_features2d(p);
  ASSERT_EQ(g.regions.keypoints.size(), 2u);
  EXPECT_EQ(g.regions.keypoints[1].size, 9.f);
}

TEST(FeatureFiles, NpyAndNpzRoundTrip) {
  Features2D f = sample2d(7, false, CV_32F);
  const std::string p = tmp("rt.npz");
  write_features2d(p, f, FeatureFormat::Npz);
  const Features2D g = read_features2d(p);
  ASSERT_EQ(g.regions.keypoints.size(), 7u);
  for (size_t i = 0; i < 7; ++i) {
    const cv::KeyPoint &a = f.regions.keypoints[i], &b = g.regions.keypoints[i];
    EXPECT_EQ(a.pt, b.pt);
    EXPECT_EQ(a.size, b.size);
    EXPECT_EQ(a.angle, b.angle);        // N x 4: some keypoints have an orientation
    EXPECT_EQ(a.response, b.response);  // "scores"
  }
  EXPECT_EQ(cv::norm(g.descriptors, f.descriptors, cv::NORM_INF), 0.0);
  f = sample2d(3, false, CV_8U);
  write_features2d(p, f, FeatureFormat::Npz);
  EXPECT_EQ(read_features2d(p).descriptors.type(), CV_8U);

  // .npy: keypoints only; N x 3 when no keypoint has an orientation.
  Features2D k;
  k.regions.keypoints = {cv::KeyPoint(1.f, 2.f, 3.f), cv::KeyPoint(4.f, 5.f, 6.f)};
  const std::string q = tmp("rt.npy");
  write_features2d(q, k, FeatureFormat::Npy);
  const Features2D h = read_features2d(q);
  ASSERT_EQ(h.regions.keypoints.size(), 2u);
  EXPECT_EQ(h.regions.keypoints[1].size, 6.f);
  EXPECT_EQ(h.regions.keypoints[1].angle, -1.f);
  EXPECT_THROW(write_features2d(q, f, FeatureFormat::Npy), PreconditionError);
}

TEST(FeatureFiles, ThreeDRoundTrip) {
  Features3D a;
  a.indices = {4, 0, 17};
  a.descriptors = (cv::Mat_<float>(3, 2) << 0.5f, 1.f, 2.25f, -3.f, 1e-7f, 8.f);
  Features3D b;
  b.points = {{0.125f, -2.f, 3.3f}, {1e-3f, 5.f, 6.f}};
  for (auto [fmt, ext] : {std::pair{FeatureFormat::Text, "txt"}, std::pair{FeatureFormat::Npz, "npz"}})
    for (const Features3D* f : {&a, &b}) {
      const std::string p = tmp(std::string("rt3d.") + ext);
      write_features3d(p, *f, fmt);
      const Features3D g = read_features3d(p);
      EXPECT_EQ(g.indices, f->indices) << ext;
      EXPECT_EQ(g.points, f->points) << ext;
      EXPECT_EQ(g.descriptors.rows, f->descriptors.rows);
      if (!f->descriptors.empty()) {
        EXPECT_EQ(cv::norm(g.descriptors, f->descriptors, cv::NORM_INF), 0.0);
      }
    }
  const std::string p = tmp("rt3d.npy");
  write_features3d(p, b, FeatureFormat::Npy);
  EXPECT_EQ(read_features3d(p).points, b.points);
  Features3D c;
  c.indices = a.indices;
  write_features3d(p, c, FeatureFormat::Npy);
  EXPECT_EQ(read_features3d(p).indices, a.indices);
  EXPECT_EQ(fbtest::slurp(tmp("rt3d.txt")).substr(0, 11), "points 2 0\n");
}

// ---------------------------------------------------------------- files NumPy wrote

TEST(FeatureFiles, ReadsWhatNumpyWrote) {
  if (!have_numpy()) GTEST_SKIP() << "python3-numpy is not installed (scripts/setup.sh installs it)";
  const std::string d = ::testing::TempDir() + "/featfiles-";
  python("k2 = np.array([[1.5, 2.5], [3.0, 4.0]], dtype=np.float64)\n"
         "np.save('" +
         d +
         "np2.npy', k2)\n"
         "k4 = np.array([[10, 20, 3, 90], [11, 21, 6, 0.5]], dtype=np.float32)\n"
         "np.save('" +
         d +
         "np4.npy', k4)\n"
         "desc = (np.arange(2 * 32) % 256).astype(np.uint8).reshape(2, 32)\n"
         "sc = np.array([0.75, 0.25], dtype=np.float32)\n"
         "np.savez('" +
         d +
         "stored.npz', keypoints=k4[:, :3], scores=sc, descriptors=desc)\n"
         "fd = np.linspace(-1, 1, 2 * 128).astype(np.float32).reshape(2, 128)\n"
         "np.savez_compressed('" +
         d +
         "deflated.npz', keypoints=k4, scores=sc, descriptors=fd)\n"
         "np.save('" +
         d +
         "idx.npy', np.array([5, 2, 9], dtype=np.int64))\n"
         "np.save('" +
         d +
         "idx1.npy', np.array([[5], [2]], dtype=np.int32))\n"
         "np.savez_compressed('" +
         d +
         "pts.npz', keypoints=np.array([[0.5, 1, 2], [3, 4, 5.25]]),"
         " descriptors=np.ones((2, 33)))\n"
         "np.save('" +
         d +
         "fortran.npy', np.asfortranarray(np.zeros((3, 2), dtype=np.float32)))\n"
         "np.save('" +
         d +
         "big.npy', np.zeros((3, 2), dtype='>f4'))\n"
         "np.save('" +
         d +
         "ints.npy', np.zeros((3, 2), dtype=np.int32))\n"
         "np.savez('" +
         d + "nokp.npz', points=np.zeros((3, 2)))");
  const Features2D a = read_features2d(d + "np2.npy");
  ASSERT_EQ(a.regions.keypoints.size(), 2u);
  EXPECT_EQ(a.regions.keypoints[0].pt, cv::Point2f(1.5f, 2.5f));
  EXPECT_EQ(a.regions.keypoints[0].size, 7.f);  // KeypointColumns::default_size
  const Features2D b = read_features2d(d + "np4.npy");
  EXPECT_EQ(b.regions.keypoints[0].angle, 90.f);
  EXPECT_EQ(b.regions.keypoints[1].size, 6.f);
  KeypointColumns sigma;  // a sigma column, an orientation in radians
  sigma.scale_to_size = 2;
  sigma.radians = true;
  const Features2D b2 = read_features2d(d + "np4.npy", FeatureFormat::Auto, sigma);
  EXPECT_EQ(b2.regions.keypoints[1].size, 12.f);
  EXPECT_NEAR(b2.regions.keypoints[1].angle, 0.5 * 180 / CV_PI, 1e-4);

  const Features2D s = read_features2d(d + "stored.npz");  // numpy.savez: stored members
  ASSERT_EQ(s.regions.keypoints.size(), 2u);
  EXPECT_EQ(s.regions.keypoints[0].response, 0.75f);
  EXPECT_EQ(s.regions.keypoints[0].angle, -1.f);
  ASSERT_EQ(s.descriptors.type(), CV_8U);
  ASSERT_EQ(s.descriptors.cols, 32);
  EXPECT_EQ(s.descriptors.at<uchar>(1, 31), 63);
  const Features2D c = read_features2d(d + "deflated.npz");  // savez_compressed: deflated members
  ASSERT_EQ(c.descriptors.type(), CV_32F);
  ASSERT_EQ(c.descriptors.cols, 128);
  EXPECT_EQ(c.descriptors.at<float>(0, 0), -1.f);
  EXPECT_EQ(c.descriptors.at<float>(1, 127), 1.f);
  EXPECT_EQ(c.regions.keypoints[1].response, 0.25f);

  EXPECT_EQ(read_features3d(d + "idx.npy").indices, (std::vector<int>{5, 2, 9}));
  EXPECT_EQ(read_features3d(d + "idx1.npy").indices, (std::vector<int>{5, 2}));
  const Features3D p = read_features3d(d + "pts.npz");
  ASSERT_EQ(p.points.size(), 2u);
  EXPECT_EQ(p.points[1], Eigen::Vector3f(3.f, 4.f, 5.25f));
  EXPECT_EQ(p.descriptors.cols, 33);

  expect_input_error([&] { read_features2d(d + "fortran.npy"); }, "fortran.npy",
                     "Fortran-ordered array (3, 2): save it in C order (numpy.ascontiguousarray)");
  expect_input_error([&] { read_features2d(d + "big.npy"); }, "big.npy", "big-endian dtype '>f4'");
  expect_input_error([&] { read_features2d(d + "ints.npy"); }, "ints.npy",
                     "keypoints of dtype '<i4': expected float32 or float64");
  expect_input_error([&] { read_features2d(d + "nokp.npz"); }, "nokp.npz",
                     "no array 'keypoints' in the archive (members: points.npy)");
}

// ---------------------------------------------------------------- malformed files

TEST(FeatureFiles, MalformedOxfordFilesGiveOneLineNamingTheLine) {
  const std::string p = tmp("bad.aff");
  auto expect = [&](const std::string& text, const std::string& what) {
    write_text(p, text);
    expect_input_error([&] { read_features2d(p); }, p, what);
  };
  expect("", "empty file");
  expect("abc\n1\n", "line 1: expected the descriptor dimension (a non-negative integer), got 'abc'");
  expect("0\n-2\n", "line 2: expected the number of regions");
  expect("0\n3\n1 2 1 0 1\n3 4 1 0 1\n", "truncated: 2 regions, the count line (line 2) declares 3");
  expect("0\n1\n1 2 1 0 1\n3 4 1 0 1\n", "line 4: more regions than the 1 the count line (line 2) declares");
  expect("0\n1\nnan 2 1 0 1\n", "line 3: value 1 is NaN");
  expect("0\n1\n1 inf 1 0 1\n", "line 3: value 2 is infinite");
  expect("0\n1\n1 2 1 0 x1\n", "line 3: value 5 'x1' is not a number");
  expect("2\n2\n1 2 1 0 1 0.5 0.5\n1 2 1 0 1 0.5\n",
         "line 4: 6 values where the rows above have 7 (descriptor dimension 1 instead of 2)");
  expect("3\n1\n1 2 1 0 1 0.5 0.5\n", "line 3: expected 8 values (u v a b c and 3 descriptor values), got 7");
  expect("0\n1\n1 2 1 2 1\n", "line 3: the ellipse [a b; b c] = [1 2; 2 1] is not positive definite");
  expect("0\n1\n1 2 -1 0 -1\n", "is not positive definite");
  expect_input_error([&] { read_features2d(tmp("missing.aff")); }, "missing.aff", "cannot read features file");
  expect_input_error([&] { read_features2d(tmp("x.dat")); }, "x.dat", "cannot tell the features format");
}

TEST(FeatureFiles, MalformedNumpyFilesGiveOneLineNamingTheArray) {
  Features2D f = sample2d(4, false, CV_32F);
  const std::string npy = tmp("bad.npy"), npz = tmp("bad.npz");
  write_features2d(npy, Features2D{f.regions, cv::Mat()}, FeatureFormat::Npy);
  const std::string good = fbtest::slurp(npy);
  write_text(npy, good.substr(0, good.size() - 5));
  expect_input_error([&] { read_features2d(npy); }, npy,
                     "truncated: shape (4, 4) of '<f4' needs 64 data bytes, the file has 59");
  write_text(npy, good + "xy");
  expect_input_error([&] { read_features2d(npy); }, npy, "2 bytes after the data of shape (4, 4)");
  write_text(npy, "PK not numpy at all");
  expect_input_error([&] { read_features2d(npy); }, npy, "not a NumPy .npy file");
  std::string h = good;
  h.replace(h.find("'shape'"), 7, "'shapf'");
  write_text(npy, h);
  expect_input_error([&] { read_features2d(npy); }, npy, "bad .npy header: unknown header key 'shapf'");
  h = good;
  h.replace(h.find("(4, 4)"), 6, "(2, 8)");
  write_text(npy, h);
  expect_input_error([&] { read_features2d(npy); }, npy,
                     "shape (2, 8), expected N x 2, N x 3 or N x 4 (x, y[, scale[, orientation]])");
  Features2D nan = f;
  nan.regions.keypoints[2].pt.y = std::nanf("");
  nan.descriptors = cv::Mat();
  write_features2d(npy, nan, FeatureFormat::Npy);
  expect_input_error([&] { read_features2d(npy); }, npy, "row 2: y is NaN");
  nan.regions.keypoints[2].pt.y = 1;
  nan.regions.keypoints[1].size = 0;
  write_features2d(npy, nan, FeatureFormat::Npy);
  expect_input_error([&] { read_features2d(npy); }, npy, "row 1: size is 0 (must be positive)");

  write_features2d(npz, f, FeatureFormat::Npz);
  const std::string zip = fbtest::slurp(npz);
  write_text(npz, zip.substr(0, zip.size() / 2));
  expect_input_error([&] { read_features2d(npz); }, npz, "not a readable .npz (zip) archive");
  Features2D nand = f;
  nand.descriptors.at<float>(3, 1) = INFINITY;
  write_features2d(npz, nand, FeatureFormat::Npz);
  expect_input_error([&] { read_features2d(npz); }, npz + ": array 'descriptors'",
                     "descriptor row 3 column 1 is infinite");
  if (have_numpy()) {
    python("np.savez('" + npz + "', keypoints=np.zeros((3, 2)), scores=np.zeros(2))");
    expect_input_error([&] { read_features2d(npz); }, npz + ": array 'scores'", "2 scores for 3 keypoints");
    python("np.savez('" + npz + "', keypoints=np.zeros((3, 2)), descriptors=np.zeros((4, 8), dtype=np.float32))");
    expect_input_error([&] { read_features2d(npz); }, npz + ": array 'descriptors'", "4 rows for 3 keypoints");
    python("np.savez('" + npz + "', keypoints=np.zeros((3, 2)), descriptors=np.zeros((3, 8), dtype=np.int16))");
    expect_input_error([&] { read_features2d(npz); }, npz + ": array 'descriptors'", "dtype '<i2' is not read");
  }
  // A flipped byte in a deflated member: libzip's CRC check.
  std::string damaged = zip;
  const size_t at = damaged.find("keypoints.npy") + 20;
  damaged[at] = static_cast<char>(damaged[at] ^ 0x55);
  write_text(npz, damaged);
  EXPECT_THROW(read_features2d(npz), InputError);
}

TEST(FeatureFiles, MalformedOpenCvFilesGiveOneLine) {
  const std::string p = tmp("bad.yml");
  auto expect = [&](const std::string& text, const std::string& what) {
    write_text(p, text);
    expect_input_error([&] { read_features2d(p); }, p, what);
  };
  expect("%YAML:1.0\n---\nkeypoints: [ [ 1, 2, 3 ] ]\n",
         "\"keypoints\"[0]: expected [x, y, size, angle, response, octave, class_id], got 3 values");
  expect("%YAML:1.0\n---\nother: 1\n", "no \"keypoints\" node");
  expect("%YAML:1.0\n---\nkeypoints: [ [ 1, .nan, 3, -1, 0, 0, -1 ] ]\n", "\"keypoints\"[0]: y is NaN");
  expect("%YAML:1.0\n---\nkeypoints: [ 1, 2, 3 ]\n", "3 numbers: not a multiple of 7");
  expect("%YAML:1.0\n---\nkeypoints: [ [ 1, 2, 3, -1, 0, 0, -1 ] ]\ndescriptors: !!opencv-matrix\n   rows: 2\n"
         "   cols: 1\n   dt: f\n   data: [ 1., 2. ]\n",
         "\"descriptors\": 2 rows for 1 keypoints");
  expect("%YAML:1.0\n---\nkeypoints: [ [ 1, 2, 3, -1, 0, 0, -1 ]\n", "malformed OpenCV FileStorage file");
}

TEST(FeatureFiles, MalformedThreeDFilesGiveOneLine) {
  const std::string p = tmp("bad3d.txt");
  auto expect = [&](const std::string& text, const std::string& what) {
    write_text(p, text);
    expect_input_error([&] { read_features3d(p); }, p, what);
  };
  expect("3 0\n1\n", "line 1: expected the header \"indices N D\" or \"points N D\"");
  expect("indices 3 0\n1\n2\n", "truncated: 2 rows, the header (line 1) declares 3");
  expect("indices 1 0\n1\n2\n", "line 3: more rows than the 1 the header (line 1) declares");
  expect("indices 1 0\n1.5\n", "line 2: index '1.5' is not a non-negative integer");
  expect("points 1 0\n1 nan 2\n", "line 2: value 2 is NaN");
  expect("points 2 2\n1 2 3 4 5\n1 2 3 4\n", "line 3: expected 5 values (x y z and 2 descriptor values), got 4");
}

// ---------------------------------------------------------------- path templates

TEST(FeatureFiles, PathTemplates) {
  InputSource file{"/data/oxford/graf/img3.ppm", "graf", "img3"};
  EXPECT_EQ(expand_feature_template("{root}/{sequence}/{name}.aff", "feats", file), "feats/graf/img3.aff");
  EXPECT_EQ(expand_feature_template("{dir}/{stem}.npz|{path}.d2-net", "", file),
            "/data/oxford/graf/img3.npz|/data/oxford/graf/img3.ppm.d2-net");
  EXPECT_EQ(expand_feature_template("{root}/x", "", file), "./x");
  EXPECT_TRUE(template_needs_file("{dir}/{stem}.npz"));
  EXPECT_FALSE(template_needs_file("{root}/{sequence}/{name}.npz"));
  expect_input_error([] { check_feature_template("{root}/{image}.aff", "$.params.path"); }, "$.params.path",
                     "unknown variable {image} in '{root}/{image}.aff' (known: {root} {sequence} {name} {path} {dir} "
                     "{stem})");
  expect_input_error([] { check_feature_template("{root/x", "$.params.path"); }, "$.params.path", "unclosed '{'");
  const InputSource generated{"", "shapes-0", "rotation@30"};
  EXPECT_EQ(expand_feature_template("{root}/{sequence}/{name}.npz", "out", generated), "out/shapes-0/rotation@30.npz");
  expect_input_error([&] { expand_feature_template("{dir}/{stem}.npz", "", generated); },
                     "shapes-0/rotation@30 (generated)", "featbench export-images SUITE --out DIR");
}

// ---------------------------------------------------------------- the features.file components

namespace {

template <class I>
std::unique_ptr<I> make(const std::string& name, const json& params = json::object()) {
  const Registry& r = builtin_registry();
  return r.create<I>(r.resolve(json{{"name", name}, {"params", params}}, Kind<I>::name, "$"));
}

std::string make_dir(const std::string& name) {
  const std::string d = tmp(name);
  fbtest::run_shell("rm -rf '" + d + "' && mkdir -p '" + d + "'");
  return d;
}

std::string input_error_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FeatureFilesComponents, DetectorReadsTheFileOfEachInput) {
  const std::string root = make_dir("det2d");
  fbtest::run_shell("mkdir -p '" + root + "/graf1'");
  const Features2D f = sample2d(5, false, CV_32F);
  write_features2d(root + "/graf1/graf3.npz", f, FeatureFormat::Npz);
  const auto det = make<Detector2D>("features.file", {{"root", root}});
  EXPECT_FALSE(det->provides_affine());  // npz has no shapes
  const cv::Mat gray(100, 120, CV_8U, cv::Scalar(0));
  const InputSource src{"/nowhere/graf3.png", "graf1", "graf3"};
  std::vector<cv::KeyPoint> kps = det->detect(gray, src);
  std::vector<cv::KeyPoint> want = f.regions.keypoints;
  canonical_order(want);
  ASSERT_EQ(kps.size(), want.size());
  for (size_t i = 0; i < kps.size(); ++i) {
    EXPECT_EQ(kps[i].pt, want[i].pt);
    EXPECT_EQ(kps[i].response, want[i].response);
  }
  // A missing file fails the call with the file's name (the case fails, the run goes on).
  EXPECT_NE(input_error_of([&] {
              det->detect(gray, {"", "graf1", "rotation@10"});
            }).find(root + "/graf1/rotation@10.npz: cannot read features file"),
            std::string::npos);
}

TEST(FeatureFilesComponents, AffRegionsComeWithTheirEllipsesUnlessAffineIsOff) {
  const std::string root = make_dir("aff");
  const Features2D f = sample2d(4, true, -1);
  write_features2d(root + "/img.hesaff", f, FeatureFormat::Oxford);
  const InputSource src{root + "/img.png", "seq", "img"};
  const cv::Mat gray(64, 64, CV_8U, cv::Scalar(0));
  cv::imwrite(src.path, gray);
  const auto det = make<Detector2D>("features.file", {{"path", "{dir}/{stem}.hesaff"}});
  EXPECT_TRUE(det->provides_affine());
  const Regions2D r = det->detect_regions(gray, src);
  ASSERT_EQ(r.shapes.size(), 4u);
  const auto circles = make<Detector2D>("features.file", {{"path", "{dir}/{stem}.hesaff"}, {"affine", false}});
  EXPECT_FALSE(circles->provides_affine());
  EXPECT_TRUE(circles->detect_regions(gray, src).shapes.empty());
  // Features named after the image file are in its pixels: an image evaluated at another size is refused.
  const cv::Mat smaller(32, 32, CV_8U, cv::Scalar(0));
  EXPECT_NE(input_error_of([&] {
              det->detect(smaller, src);
            }).find("(64x64) for an image featbench evaluates at 32x32 (the dataset's max_side scaled it)"),
            std::string::npos);
  // A generated view has no file for {dir}/{stem}.
  EXPECT_NE(input_error_of([&] {
              det->detect(gray, {"", "seq", "rotation@30"});
            }).find("featbench export-images"),
            std::string::npos);
  // Templates are checked when the suite is read.
  const Registry& reg = builtin_registry();
  EXPECT_NE(input_error_of([&] {
              reg.resolve(json{{"name", "features.file"}, {"params", {{"path", "{root}/{image}.aff"}}}}, "detector2d",
                          "$.tasks[0].detectors[0]");
            }).find("$.tasks[0].detectors[0].params.path: unknown variable {image}"),
            std::string::npos);
}

TEST(FeatureFilesComponents, DescriptorGivesTheFileRowOfEachHandedKeypoint) {
  const std::string root = make_dir("desc2d");
  Features2D f = sample2d(6, false, CV_8U);
  // SIFT-like: two keypoints at one position, told apart by their orientation.
  f.regions.keypoints[5].pt = f.regions.keypoints[4].pt;
  f.regions.keypoints[5].angle = 200.f;
  fbtest::run_shell("mkdir -p '" + root + "/s'");
  write_features2d(root + "/s/a.npz", f, FeatureFormat::Npz);
  const InputSource src{"", "s", "a"};
  const cv::Mat gray(100, 120, CV_8U, cv::Scalar(0));
  const auto det = make<Detector2D>("features.file", {{"root", root}});
  const std::vector<cv::KeyPoint> kps = det->detect(gray, src);  // canonical order, not the file's
  for (const char* distance : {"hamming", "l2"}) {
    const auto desc = make<Descriptor2D>("features.file", {{"root", root}, {"distance", distance}});
    const Described d = desc->compute(gray, kps, src);
    ASSERT_EQ(d.keypoints.size(), 6u);
    EXPECT_EQ(d.descriptors.type(), std::string(distance) == "l2" ? CV_32F : CV_8U);
    for (size_t i = 0; i < kps.size(); ++i) {
      size_t j = 0;  // the file row of this keypoint
      while (!(f.regions.keypoints[j].pt == kps[i].pt && f.regions.keypoints[j].angle == kps[i].angle)) ++j;
      cv::Mat want;
      f.descriptors.row(static_cast<int>(j)).convertTo(want, d.descriptors.type());
      EXPECT_EQ(cv::norm(d.descriptors.row(static_cast<int>(i)), want, cv::NORM_INF), 0.0) << distance << " " << i;
    }
  }
  // A keypoint the file does not hold is an error, not dropped.
  std::vector<cv::KeyPoint> other = kps;
  other[2].pt.x += 0.01f;
  const auto desc = make<Descriptor2D>("features.file", {{"root", root}});
  EXPECT_NE(input_error_of([&] { desc->compute(gray, other, src); })
                .find("is not among the file's 6 keypoints (within 1e-3 px): the features.file descriptor describes "
                      "the keypoints of its files, so pair it with the features.file detector on the same files"),
            std::string::npos);
  // Within 1e-3 px is the same keypoint.
  other[2].pt.x -= 0.0095f;
  EXPECT_NO_THROW(desc->compute(gray, other, src));
  const auto dim = make<Descriptor2D>("features.file", {{"root", root}, {"dimension", 128}});
  EXPECT_NE(input_error_of([&] {
              dim->compute(gray, kps, src);
            }).find("descriptors of dimension 5, the component's dimension is 128"),
            std::string::npos);
  // Float rows for hamming must be bytes.
  write_features2d(root + "/s/a.npz", sample2d(6, false, CV_32F), FeatureFormat::Npz);
  const auto ham = make<Descriptor2D>("features.file", {{"root", root}, {"distance", "hamming"}});
  EXPECT_NE(input_error_of([&] {
              ham->compute(gray, det->detect(gray, src), src);
            }).find("the hamming distance needs bytes of packed bits"),
            std::string::npos);
}

TEST(FeatureFilesComponents, ThreeDIndicesAndCoordinates) {
  const std::string root = make_dir("f3d");
  Cloud c;
  for (int i = 0; i < 50; ++i) c.points.emplace_back(0.1f * i, 0.05f * (i % 7), 0.f);
  const double mr = mesh_resolution(c);
  Features3D byindex;
  byindex.indices = {7, 3, 40};
  byindex.descriptors = (cv::Mat_<float>(3, 2) << 1, 2, 3, 4, 5, 6);
  write_features3d(root + "/bunny.txt", byindex, FeatureFormat::Text);
  const InputSource src{"", "bunny", "bunny"};
  const auto det = make<Keypoint3D>("features.file", {{"path", "{root}/{name}.txt"}, {"root", root}});
  EXPECT_EQ(det->detect(c, mr, src), (std::vector<int>{3, 7, 40}));  // sorted, as Keypoint3D::detect gives them
  const auto desc = make<Descriptor3D>("features.file", {{"path", "{root}/{name}.txt"}, {"root", root}});
  const Described3D d = desc->compute(c, {40, 7}, mr, src);
  ASSERT_EQ(d.descriptors.rows, 2);
  EXPECT_EQ(d.descriptors.at<float>(0, 0), 5.f);
  EXPECT_EQ(d.descriptors.at<float>(1, 1), 2.f);
  EXPECT_NE(input_error_of([&] {
              desc->compute(c, {8}, mr, src);
            }).find("keypoint 0 (cloud point 8) is not among the file's 3 keypoints"),
            std::string::npos);
  // Coordinates: the nearest cloud point within the tolerance (0.5 mesh resolutions).
  Features3D bycoord;
  bycoord.points = {c.points[12] + Eigen::Vector3f(0.2f * static_cast<float>(mr), 0, 0), c.points[30]};
  write_features3d(root + "/bunny.txt", bycoord, FeatureFormat::Text);
  EXPECT_EQ(det->detect(c, mr, src), (std::vector<int>{12, 30}));
  bycoord.points[0] = c.points[12] + Eigen::Vector3f(0, 0, 2.f * static_cast<float>(mr));
  write_features3d(root + "/bunny.txt", bycoord, FeatureFormat::Text);
  EXPECT_NE(input_error_of([&] {
              det->detect(c, mr, src);
            }).find("mesh resolutions from the cloud (tolerance 0.5): its coordinates are not of this cloud"),
            std::string::npos);
  byindex.indices = {7, 50};
  byindex.descriptors = cv::Mat();
  write_features3d(root + "/bunny.txt", byindex, FeatureFormat::Text);
  EXPECT_NE(input_error_of([&] {
              det->detect(c, mr, src);
            }).find("keypoint 1: index 50 outside the cloud of 50 points"),
            std::string::npos);
}

// ---------------------------------------------------------------- export-images, end to end

namespace {

json read_json_file(const std::string& path) { return json::parse(fbtest::slurp(path)); }

json run_suite_text(const std::string& text) {
  Suite s = parse_suite(text, "t.json", builtin_registry());
  RunSettings rs;
  rs.seed = s.seed;  // as `featbench run` (and export-images) take it
  rs.repetitions = 1;
  rs.threads = 2;
  return run_suite(s, rs, false).report;
}

// The record of each (detector name, item, transform@level).
std::map<std::string, json> records_by_detector(const json& report) {
  std::map<std::string, json> out;
  for (const auto& r : report["records"]) {
    const json& c = r["components"];
    const std::string who = c.contains("detector") ? c["detector"]["name"].get<std::string>() : "?";
    const json& t = r["transform"];
    const std::string at = t["name"].get<std::string>() + "@" + (t["level"].is_null() ? "" : t["level"].dump());
    out[who + "|" + r["dataset"]["item"].get<std::string>() + "|" + at] = r;
  }
  return out;
}

std::string export_images(const std::string& suite_path, const std::string& out, int* rc) {
  std::string log;
  *rc = fbtest::run_shell(fbtest::cli() + " export-images '" + suite_path + "' --out '" + out + "' --quiet", &log);
  return log;
}

}  // namespace

// The pairing and naming proof: featbench's own harris, run on the images
// export-images wrote and saved with write_features2d, scores exactly as
// harris itself in the same suite (the files hold the same keypoints).
TEST(ExportImages, FeaturesOfTheExportedImagesScoreExactlyAsTheDetector) {
  const std::string dir = make_dir("export2d"), out = dir + "/images";
  const std::string suite = R"({"name": "exp", "seed": 3, "tasks": [{"task": "repeatability2d", "label": "rep",
    "detectors": ["harris"], "dataset": {"name": "synthetic2d", "params": {"count": 2, "width": 160, "height": 120}},
    "transforms": [{"name": "rotation", "levels": [20]}, {"name": "scale", "levels": [1.25]}]}]})";
  write_text(dir + "/suite.json", suite);
  int rc = 0;
  const std::string log = export_images(dir + "/suite.json", out, &rc);
  ASSERT_EQ(rc, 0) << log;
  const json m = read_json_file(out + "/manifest.json");
  ASSERT_EQ(m["images"].size(), 6u) << m.dump(1);  // 2 items, 2 views each
  ASSERT_EQ(m["homographies"].size(), 4u);
  const auto harris = make<Detector2D>("harris");
  std::set<std::string> exported_cases;
  for (const auto& im : m["images"]) {
    const std::string file = out + "/" + im["file"].get<std::string>();
    std::string sum;
    ASSERT_EQ(fbtest::run_shell("sha256sum '" + file + "'", &sum), 0);
    EXPECT_EQ(sum.substr(0, 64), im["sha256"].get<std::string>()) << file;
    const cv::Mat gray = cv::imread(file, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(gray.type(), CV_8UC1) << file;
    EXPECT_EQ(gray.cols, im["width"].get<int>());
    Features2D f;
    f.regions.keypoints = harris->detect(gray);
    write_features2d(out + "/" + im["sequence"].get<std::string>() + "/" + im["name"].get<std::string>() + ".npz", f,
                     FeatureFormat::Npz);
    for (const auto& c : im["cases"]) exported_cases.insert(c.get<std::string>());
  }
  // scale@1.25 about the image centre: H = [1.25 0 tx; 0 1.25 ty; 0 0 1].
  const std::string h = out + "/shapes-0/H_shapes-0_to_scale@1.25.txt";
  const cv::Matx33d H = read_homography(h);
  EXPECT_NEAR(H(0, 0), 1.25, 1e-12) << fbtest::slurp(h);
  EXPECT_NEAR(H(2, 2), 1.0, 1e-12);

  const json base = run_suite_text(suite);
  std::set<std::string> run_cases;
  for (const auto& r : base["records"]) run_cases.insert(r["case_id"].get<std::string>());
  EXPECT_EQ(exported_cases, run_cases);  // the manifest's case ids are the run's

  json both = json::parse(suite);
  both["tasks"][0]["detectors"].push_back({{"name", "features.file"}, {"params", {{"root", out}}}});
  const auto by = records_by_detector(run_suite_text(both.dump()));
  int compared = 0;
  for (const auto& [key, r] : by) {
    if (key.rfind("harris|", 0) != 0) continue;
    const json& f = by.at("features.file|" + key.substr(7));
    ASSERT_EQ(f["status"], "ok") << f.dump();
    for (const char* metric : {"n_a", "n_b", "correspondences", "repeatability", "point_repeatability"})
      EXPECT_EQ(f["metrics"][metric], r["metrics"][metric]) << key << " " << metric;
    ++compared;
  }
  EXPECT_EQ(compared, 4);
}

// Detector and descriptor from files in matching2d: SIFT keypoints and
// descriptors written for the exported images match exactly as sift.opencv
// + sift.opencv in the same suite.
TEST(ExportImages, DescriptorsFromFilesMatchAsTheDescriptor) {
  const std::string dir = make_dir("exportmatch"), out = dir + "/images";
  const std::string suite = R"({"seed": 4, "tasks": [{"task": "matching2d", "label": "m",
    "pairs": [{"detector": "sift.opencv", "descriptor": "sift.opencv"}],
    "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 200, "height": 160, "kind": "shapes"}},
    "transforms": [{"name": "rotation", "levels": [30]}]}]})";
  write_text(dir + "/suite.json", suite);
  int rc = 0;
  const std::string log = export_images(dir + "/suite.json", out, &rc);
  ASSERT_EQ(rc, 0) << log;
  const json m = read_json_file(out + "/manifest.json");
  const auto det = make<Detector2D>("sift.opencv");
  const auto desc = make<Descriptor2D>("sift.opencv");
  for (const auto& im : m["images"]) {
    const cv::Mat gray = cv::imread(out + "/" + im["file"].get<std::string>(), cv::IMREAD_UNCHANGED);
    const Described d = desc->compute(gray, det->detect(gray));
    Features2D f;
    f.regions.keypoints = d.keypoints;
    f.descriptors = d.descriptors;
    write_features2d(out + "/" + im["sequence"].get<std::string>() + "/" + im["name"].get<std::string>() + ".yml", f,
                     FeatureFormat::OpenCV);
  }
  json both = json::parse(suite);
  const json file = {{"name", "features.file"}, {"params", {{"root", out}, {"path", "{root}/{sequence}/{name}.yml"}}}};
  both["tasks"][0]["pairs"].push_back({{"detector", file}, {"descriptor", file}});
  const json report = run_suite_text(both.dump());
  ASSERT_EQ(report["records"].size(), 2u);
  const json& a = report["records"][0];
  const json& b = report["records"][1];
  ASSERT_EQ(a["status"], "ok") << a.dump();
  ASSERT_EQ(b["status"], "ok") << b.dump();
  EXPECT_GT(a["metrics"]["correspondences"].get<double>(), 20);
  EXPECT_EQ(a["metrics"], b["metrics"]);
}

// Graffiti: graf1 -> graf3 exported with the published homography, and
// Oxford .aff regions written for both images, read back by features.file
// and scored as ellipses (repeatability2d's affine path):
// - harris' keypoints as circles (a = c = 1 / r^2) score as harris itself
//   (magnification 1: the circle of radius size / 2 is harris' region);
// - graf1's circles and, for graf3, their exact images under H linearised at
//   each centre (x' = H(x), M' = J^-T M J^-1, the mapping the metric applies)
//   overlap perfectly as ellipses (measured: mean overlap error 7e-7, float
//   rounding; all 587 common regions correspond), while the same regions
//   reduced to circles of equal area (affine false) overlap with error 0.25
//   on average: the 30 degree viewpoint change makes them anisotropic.
TEST(ExportImages, GraffitiPairWithOxfordRegions) {
  const std::string dir = make_dir("exportgraf"), out = dir + "/images";
  const std::string suite =
      R"({"tasks": [{"task": "repeatability2d", "label": "g", "detectors": ["harris"], "dataset": "graffiti"}]})";
  write_text(dir + "/suite.json", suite);
  int rc = 0;
  const std::string log = export_images(dir + "/suite.json", out, &rc);
  ASSERT_EQ(rc, 0) << log;
  const json m = read_json_file(out + "/manifest.json");
  ASSERT_EQ(m["images"].size(), 2u);
  EXPECT_EQ(m["images"][0]["file"], "graf1/graf1.png");
  EXPECT_EQ(m["images"][1]["file"], "graf1/graf3.png");
  EXPECT_EQ(m["homographies"][0]["file"], "graf1/H_graf1_to_graf3.txt");
  const cv::Matx33d H = read_homography(opencv_doc_dir() + "/data/H1to3p.xml");
  const cv::Matx33d exported = read_homography(out + "/graf1/H_graf1_to_graf3.txt");
  for (int k = 0; k < 9; ++k) EXPECT_EQ(exported.val[k], H.val[k]);  // %.17g: exact
  const auto harris = make<Detector2D>("harris");
  Features2D circles1;
  for (const char* name : {"graf1", "graf3"}) {
    const cv::Mat gray = cv::imread(out + "/graf1/" + name + ".png", cv::IMREAD_UNCHANGED);
    Features2D f;
    f.regions.keypoints = harris->detect(gray);
    for (const auto& k : f.regions.keypoints) {
      const float r = 0.5f * k.size;
      f.regions.shapes.push_back({1.f / (r * r), 0.f, 1.f / (r * r)});
    }
    write_features2d(out + "/graf1/" + name + ".aff", f, FeatureFormat::Oxford);
    if (std::string(name) == "graf1") circles1 = f;
  }
  // graf3: graf1's regions mapped through H, linearised at each centre.
  Features2D mapped;
  for (size_t i = 0; i < circles1.regions.keypoints.size(); ++i) {
    const cv::Point2f c = circles1.regions.keypoints[i].pt;
    const cv::Vec3d h = H * cv::Vec3d(c.x, c.y, 1);
    const double x = h[0] / h[2], y = h[1] / h[2];
    const cv::Matx22d J =
        cv::Matx22d(H(0, 0) - x * H(2, 0), H(0, 1) - x * H(2, 1), H(1, 0) - y * H(2, 0), H(1, 1) - y * H(2, 1)) *
        (1.0 / h[2]);
    const AffineShape& s = circles1.regions.shapes[i];
    const cv::Matx22d Ji = J.inv();
    const cv::Matx22d M = Ji.t() * cv::Matx22d(s.a, s.b, s.b, s.c) * Ji;
    mapped.regions.keypoints.emplace_back(static_cast<float>(x), static_cast<float>(y), 1.f);
    mapped.regions.shapes.push_back(
        {static_cast<float>(M(0, 0)), static_cast<float>(0.5 * (M(0, 1) + M(1, 0))), static_cast<float>(M(1, 1))});
  }
  write_features2d(out + "/graf1/graf1.mapped.aff", circles1, FeatureFormat::Oxford);
  write_features2d(out + "/graf1/graf3.mapped.aff", mapped, FeatureFormat::Oxford);

  json both = json::parse(suite);
  auto& dets = both["tasks"][0]["detectors"];
  dets.push_back({{"name", "features.file"}, {"params", {{"root", out}, {"path", "{root}/{sequence}/{name}.aff"}}}});
  const std::string mp = "{root}/{sequence}/{name}.mapped.aff";
  dets.push_back({{"name", "features.file"}, {"params", {{"root", out}, {"path", mp}}}});
  dets.push_back({{"name", "features.file"}, {"params", {{"root", out}, {"path", mp}, {"affine", false}}}});
  const json report = run_suite_text(both.dump());
  ASSERT_EQ(report["records"].size(), 4u);
  for (const auto& r : report["records"]) ASSERT_EQ(r["status"], "ok") << r.dump();
  const json& h = report["records"][0]["metrics"];
  const json& c = report["records"][1]["metrics"];
  const json& e = report["records"][2]["metrics"];
  const json& o = report["records"][3]["metrics"];
  // Harris' circles as .aff regions: harris' numbers.
  EXPECT_GT(h["correspondences"].get<double>(), 100);
  EXPECT_EQ(c["n_a"], h["n_a"]);
  EXPECT_EQ(c["correspondences"], h["correspondences"]);
  EXPECT_NEAR(c["repeatability"].get<double>(), h["repeatability"].get<double>(), 1e-12);
  // Exact affine images: every common region corresponds, overlap error ~0.
  EXPECT_EQ(e["repeatability"], 1.0);
  EXPECT_GT(e["correspondences"].get<double>(), 500);
  EXPECT_LT(e["mean_overlap_error"].get<double>(), 1e-4);
  EXPECT_GT(o["mean_overlap_error"].get<double>(), 0.2);  // circles: the shapes were not used
}

// 3D: the clouds export-images writes read back (featbench's PLY reader) to
// the clouds the task evaluates: iss3d.pcl on them, with normals estimated
// as the task does, written as coordinates, scores as iss3d.pcl.
TEST(ExportImages, CloudsAndKeypointCoordinates) {
  FBTEST_REQUIRE(PCL);  // iss3d.pcl and normals.pcl
  const std::string dir = make_dir("export3d"), out = dir + "/clouds";
  const std::string suite =
      R"({"seed": 5, "tasks": [{"task": "repeatability3d", "label": "r3", "detectors": ["iss3d.pcl"],
    "dataset": {"name": "shapes3d", "params": {"shapes": "box", "points": 3000}},
    "transforms": [{"name": "rigid", "levels": [15]}, {"name": "noise3d", "levels": [0.2]}]}]})";
  write_text(dir + "/suite.json", suite);
  int rc = 0;
  const std::string log = export_images(dir + "/suite.json", out, &rc);
  ASSERT_EQ(rc, 0) << log;
  const json m = read_json_file(out + "/manifest.json");
  ASSERT_EQ(m["clouds"].size(), 3u) << m.dump(1);
  ASSERT_EQ(m["transforms"].size(), 2u);
  const auto normals = make<Normals3D>("normals.pcl");
  const auto iss = make<Keypoint3D>("iss3d.pcl");
  for (const auto& c : m["clouds"]) {
    size_t dropped = 0;
    Cloud cloud = load_cloud_file(out + "/" + c["file"].get<std::string>(), &dropped);
    ASSERT_EQ(cloud.size(), c["points"].get<size_t>());
    const double mr = c["mesh_resolution"].get<double>();
    cloud.normals = normals->estimate(cloud, mr);
    Features3D f;
    for (int i : iss->detect(cloud, mr)) f.points.push_back(cloud.points[static_cast<size_t>(i)]);
    ASSERT_GT(f.points.size(), 5u);
    write_features3d(out + "/" + c["sequence"].get<std::string>() + "/" + c["name"].get<std::string>() + ".txt", f,
                     FeatureFormat::Text);
  }
  json both = json::parse(suite);
  both["tasks"][0]["detectors"].push_back({{"name", "features.file"}, {"params", {{"root", out}}}});
  const auto by = records_by_detector(run_suite_text(both.dump()));
  int compared = 0;
  for (const auto& [key, r] : by) {
    if (key.rfind("iss3d.pcl|", 0) != 0) continue;
    const json& f = by.at("features.file|" + key.substr(10));
    ASSERT_EQ(f["status"], "ok") << f.dump();
    EXPECT_EQ(f["metrics"], r["metrics"]) << key;
    ++compared;
  }
  EXPECT_EQ(compared, 2);
}

TEST(ExportImages, RefusesConflictsAndBadOutputs) {
  const std::string dir = make_dir("exportbad");
  // Two tasks, one item name, different images (the sizes differ).
  write_text(dir + "/conflict.json", R"({"tasks": [
    {"task": "repeatability2d", "label": "a", "detectors": ["harris"],
     "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 96, "height": 96}}, "transforms": [{"name": "rotation", "levels": [10]}]},
    {"task": "repeatability2d", "label": "b", "detectors": ["harris"],
     "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 128, "height": 96}}, "transforms": [{"name": "rotation", "levels": [10]}]}]})");
  int rc = 0;
  std::string log = export_images(dir + "/conflict.json", dir + "/c", &rc);
  EXPECT_EQ(rc, 2) << log;
  EXPECT_NE(log.find("featbench: error: shapes-0/shapes-0.png: two different inputs would be written under this name: "
                     "task 'a' (shapes-0/shapes-0 (generated)) and task 'b' (shapes-0/shapes-0 (generated))"),
            std::string::npos)
      << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_FALSE(std::ifstream(dir + "/c/manifest.json").good());
  // The same images twice (two tasks on one dataset) are one file with both tasks' cases.
  write_text(dir + "/same.json", R"({"tasks": [
    {"task": "repeatability2d", "label": "a", "detectors": ["harris"],
     "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 96, "height": 96}}, "transforms": [{"name": "rotation", "levels": [10]}]},
    {"task": "matching2d", "label": "m", "detectors": ["harris"], "descriptors": ["ssd"],
     "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 96, "height": 96}}, "transforms": [{"name": "rotation", "levels": [10]}]},
    {"task": "edges2d", "detectors": ["cumani"], "dataset": {"name": "synthetic-edges", "params": {"count": 1}}}]})");
  log = export_images(dir + "/same.json", dir + "/s", &rc);
  EXPECT_EQ(rc, 0) << log;
  EXPECT_NE(log.find("featbench: not exported: edges2d (edges2d): its components take no features files"),
            std::string::npos)
      << log;
  const json m = read_json_file(dir + "/s/manifest.json");
  ASSERT_EQ(m["images"].size(), 2u);
  EXPECT_EQ(m["images"][1]["cases"], json({"a/harris/shapes-0/rotation@10", "m/harris+ssd/shapes-0/rotation@10"}));
  // --out: a file, a symbolic link, a missing parent are refused before anything is built (exit 4).
  write_text(dir + "/afile", "x");
  fbtest::run_shell("ln -s '" + dir + "/s' '" + dir + "/link'");
  for (const std::string& bad : {dir + "/afile", dir + "/link", dir + "/no/such/dir"}) {
    log = export_images(dir + "/same.json", bad, &rc);
    EXPECT_EQ(rc, 4) << bad << ": " << log;
  }
  // A features.file template naming the image file of a generated view fails its cases (exit 3), saying why.
  write_text(dir + "/generated.json", R"({"tasks": [{"task": "repeatability2d", "detectors": [
     {"name": "features.file", "params": {"path": "{dir}/{stem}.npz"}}],
     "dataset": {"name": "synthetic2d", "params": {"count": 1, "width": 96, "height": 96}}, "transforms": [{"name": "rotation", "levels": [10]}]}]})");
  log.clear();
  rc = fbtest::run_shell(fbtest::cli() + " run '" + dir + "/generated.json' --quiet --out '" + dir + "/g.json'", &log);
  EXPECT_EQ(rc, 3) << log;
  const json g = read_json_file(dir + "/g.json");
  EXPECT_NE(g["records"][0]["error"].get<std::string>().find("featbench export-images SUITE --out DIR"),
            std::string::npos)
      << g["records"][0]["error"];
}

// The README's examples of each format read as they say.
TEST(FeatureFiles, ReadmeExamplesRead) {
  const std::string readme = fbtest::slurp(std::string(FB_SOURCE_DIR) + "/README.md");
  // The section ends at the next heading (### External commands follows it).
  const size_t from = readme.find("### Features from files");
  const size_t to = std::min(readme.find("\n## ", from), readme.find("\n### ", from + 4));
  ASSERT_NE(from, std::string::npos);
  std::vector<std::pair<std::string, std::string>> blocks;  // (language, text)
  for (size_t at = readme.find("```", from); at < to; at = readme.find("```", at)) {
    const size_t eol = readme.find('\n', at), end = readme.find("\n```", eol);
    blocks.emplace_back(readme.substr(at + 3, eol - at - 3), readme.substr(eol + 1, end - eol));
    at = end + 4;
  }
  ASSERT_EQ(blocks.size(), 5u);  // the suite, Oxford, OpenCV, NumPy, 3D
  write_text(tmp("readme.aff"), blocks[1].second);
  const Features2D aff = read_features2d(tmp("readme.aff"));
  EXPECT_EQ(aff.regions.keypoints.size(), 3u);
  EXPECT_EQ(aff.regions.shapes.size(), 3u);
  write_text(tmp("readme.yml"), blocks[2].second);
  const Features2D yml = read_features2d(tmp("readme.yml"));
  EXPECT_EQ(yml.regions.keypoints.size(), 2u);
  EXPECT_EQ(yml.descriptors.cols, 3);
  write_text(tmp("readme.txt"), blocks[4].second);
  EXPECT_EQ(read_features3d(tmp("readme.txt")).points.size(), 3u);
  if (have_numpy()) {
    std::string py = blocks[3].second;
    const std::string d = make_dir("readme");
    for (size_t at; (at = py.find("\"feats/graf1/")) != std::string::npos;) py.replace(at + 1, 12, d + "/");
    python(py.substr(py.find('\n') + 1));  // without its own "import numpy as np"
    EXPECT_EQ(read_features2d(d + "/graf3.npy").regions.keypoints.size(), 2u);
    const Features2D z = read_features2d(d + "/graf3.npz");
    EXPECT_EQ(z.regions.keypoints[0].response, 0.9f);
    EXPECT_EQ(z.descriptors.cols, 128);
  }
}
