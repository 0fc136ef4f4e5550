// Transforms: the returned homography is where the image content really goes
// (a blob's centroid follows H), photometric transforms are what they say, and
// randomness follows the seed.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "harness/app/builtin.hpp"
#include "harness/geometry/geometry2d.hpp"
#include "datasets/transforms2d.hpp"

using namespace fb;

namespace {

std::unique_ptr<Transform2D> make(const std::string& name, const json& params = json::object()) {
  const Registry& r = builtin_registry();
  return r.create<Transform2D>(r.resolve(json{{"name", name}, {"params", params}}, "transform2d", "$"));
}

cv::Mat blob_image(cv::Size s, cv::Point2d p, double sigma) {
  cv::Mat img(s, CV_8UC3);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const double v = 250 * std::exp(-((x - p.x) * (x - p.x) + (y - p.y) * (y - p.y)) / (2 * sigma * sigma));
      img.at<cv::Vec3b>(y, x) = cv::Vec3b::all(cv::saturate_cast<uchar>(v));
    }
  return img;
}

cv::Point2d centroid(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  const cv::Moments m = cv::moments(g, false);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

struct GeoCase {
  std::string name;
  double level;
  json params;
};
void PrintTo(const GeoCase& c, std::ostream* os) { *os << c.name; }


class GeometricTransform : public ::testing::TestWithParam<GeoCase> {};

TEST_P(GeometricTransform, ContentFollowsTheHomography) {
  const cv::Size s(320, 240);
  for (const cv::Point2d p : {cv::Point2d(100.3, 80.6), cv::Point2d(210.5, 150.2), cv::Point2d(160, 120)}) {
    const cv::Mat img = blob_image(s, p, 3.0);
    const TransformedImage t = make(GetParam().name, GetParam().params)->apply(img, GetParam().level, 1);
    const cv::Point2d expected = apply_homography(t.H, p);
    const cv::Point2d got = centroid(t.image);
    // 0.35 px: bilinear resampling of an 8-bit blob (and, for viewpoint, the
    // blob's own projective distortion) shift the centroid slightly.
    EXPECT_NEAR(got.x, expected.x, 0.35) << GetParam().name << " at " << p;
    EXPECT_NEAR(got.y, expected.y, 0.35) << GetParam().name << " at " << p;
  }
}

INSTANTIATE_TEST_SUITE_P(All, GeometricTransform,
                         ::testing::Values(GeoCase{"rotation", 30, json::object()},
                                           GeoCase{"rotation", -75, json::object()},
                                           GeoCase{"scale", 1.5, json::object()}, GeoCase{"scale", 0.8, json::object()},
                                           GeoCase{"viewpoint", 40, json::object()},
                                           GeoCase{"viewpoint", -30, {{"axis", "horizontal"}}},
                                           GeoCase{"translation", 12, json::object()}),
                         [](const auto& info) { return info.param.name + std::to_string(info.index); });

TEST(Transforms, IdentityLevelsGiveIdentityHomography) {
  const cv::Size s(320, 240);
  EXPECT_LT(cv::norm(cv::Mat(rotation_homography(s, 0) - cv::Matx33d::eye())), 1e-12);
  EXPECT_LT(cv::norm(cv::Mat(scale_homography(s, 1) - cv::Matx33d::eye())), 1e-12);
  EXPECT_LT(cv::norm(cv::Mat(viewpoint_homography(s, 0, 1.0, true) - cv::Matx33d::eye())), 1e-9);
}

TEST(Transforms, ViewpointKeepsTheCentreAndForeshortens) {
  const cv::Size s(641, 481);
  const cv::Matx33d H = viewpoint_homography(s, 40, 1.0, true);
  const cv::Point2d c = apply_homography(H, {320, 240});
  EXPECT_NEAR(c.x, 320, 1e-6);
  EXPECT_NEAR(c.y, 240, 1e-6);
  // The side that tilts away shrinks, the other grows.
  const double left = cv::norm(apply_homography(H, {0, 0}) - apply_homography(H, {0, 480}));
  const double right = cv::norm(apply_homography(H, {640, 0}) - apply_homography(H, {640, 480}));
  EXPECT_GT(left, 480);
  EXPECT_LT(right, 480);
}

TEST(Transforms, PhotometricTransformsKeepGeometry) {
  const cv::Mat img(60, 80, CV_8UC3, cv::Scalar(100, 100, 100));
  const auto ill = make("illumination", {{"offset", 20}})->apply(img, 1.5, 0);
  EXPECT_EQ(ill.H, cv::Matx33d::eye());
  EXPECT_EQ(ill.image.at<cv::Vec3b>(10, 10)[0], 170);  // 1.5 * 100 + 20
  const auto sat = make("illumination")->apply(img, 3.0, 0);
  EXPECT_EQ(sat.image.at<cv::Vec3b>(10, 10)[0], 255);  // saturates
  const auto grad = make("illumination-gradient")->apply(img, 1.0, 0);
  EXPECT_NEAR(grad.image.at<cv::Vec3b>(30, 0)[0], 50, 1);    // gain 0.5 at the left edge
  EXPECT_NEAR(grad.image.at<cv::Vec3b>(30, 79)[0], 150, 1);  // gain 1.5 at the right edge
  const auto blur = make("blur")->apply(img, 2.0, 0);
  EXPECT_EQ(blur.image.at<cv::Vec3b>(30, 40)[0], 100);  // flat stays flat
  const auto jpeg = make("jpeg")->apply(img, 50, 0);
  EXPECT_EQ(jpeg.image.size(), img.size());
}

TEST(Transforms, NoiseFollowsTheSeed) {
  const cv::Mat img(60, 80, CV_8UC3, cv::Scalar(100, 100, 100));
  const auto t = make("noise");
  const cv::Mat a = t->apply(img, 10, 42).image, b = t->apply(img, 10, 42).image, c = t->apply(img, 10, 43).image;
  EXPECT_EQ(cv::norm(a, b, cv::NORM_L1), 0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0);
  cv::Scalar mean, sd;
  cv::Mat f;
  a.convertTo(f, CV_32F);
  cv::meanStdDev(f - 100, mean, sd);
  EXPECT_NEAR(sd[0], 10, 0.5);
}

TEST(Transforms, OutOfFramePixelsAreBlack) {
  const cv::Mat img(100, 100, CV_8UC3, cv::Scalar(200, 200, 200));
  const auto t = make("translation", {{"direction", "x"}})->apply(img, 20, 0);
  EXPECT_EQ(t.image.at<cv::Vec3b>(50, 5)[0], 0);
  EXPECT_EQ(t.image.at<cv::Vec3b>(50, 50)[0], 200);
}

}  // namespace
