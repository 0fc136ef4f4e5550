// featbench's repeatability against OpenCV's own cv::evaluateFeatureDetector
// (modules/features2d/src/evaluation.cpp) on the real Graffiti pair graf1 ->
// graf3 with its published homography, on the same keypoints.
//
// Known differences, which the test separates:
//  1. Common part: OpenCV filters image-1 keypoints by image 1 only and
//     image-2 keypoints by their projection into image 1 (its image-1 points
//     are never required to project into image 2). featbench's
//     common_part = "opencv" reproduces that; the default "vgg" also requires
//     both, so its region counts are smaller.
//  2. Overlap: OpenCV samples each overlap on a grid (about 50 steps across
//     the smaller bounding-box side); featbench computes it exactly. Pairs
//     near the 40% threshold can fall either side, so correspondences agree to
//     within about 1%, not always exactly. Measured: SIFT (1500) 535 vs 535,
//     ORB (800) 392 vs 393, Harris (top 1000) 228 vs 229.
#include <gtest/gtest.h>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "harness/app/builtin.hpp"
#include "datasets/images2d.hpp"
#include "detectors/detector2d.hpp"
#include "harness/metrics/repeatability2d.hpp"

#include "test_util.hpp"

using namespace fb;

namespace {

struct Graffiti {
  cv::Mat g1, g3;
  cv::Matx33d H;
};

Graffiti load() {
  const std::string d = opencv_doc_dir() + "/data/";
  Graffiti g;
  cv::cvtColor(read_image(d + "graf1.png"), g.g1, cv::COLOR_BGR2GRAY);
  cv::cvtColor(read_image(d + "graf3.png"), g.g3, cv::COLOR_BGR2GRAY);
  g.H = read_homography(d + "H1to3p.xml");
  return g;
}

struct AgreementCase {
  std::string detector;
  json params;
};
void PrintTo(const AgreementCase& c, std::ostream* os) { *os << c.detector; }


class OpenCvEvaluation : public ::testing::TestWithParam<AgreementCase> {};

TEST_P(OpenCvEvaluation, AgreesWithEvaluateFeatureDetector) {
  const Graffiti g = load();
  const Registry& reg = builtin_registry();
  const auto det = reg.create<Detector2D>(
      reg.resolve(json{{"name", GetParam().detector}, {"params", GetParam().params}}, "detector2d", "$"));
  std::vector<cv::KeyPoint> k1 = det->detect(g.g1), k3 = det->detect(g.g3);
  ASSERT_GT(k1.size(), 100u);

  float cv_rep = 0;
  int cv_corr = 0;
  std::vector<cv::KeyPoint> c1 = k1, c3 = k3;
  cv::evaluateFeatureDetector(g.g1, g.g3, cv::Mat(g.H), &c1, &c3, cv_rep, cv_corr, cv::Ptr<cv::FeatureDetector>());

  RepeatabilityOptions opt;
  opt.common_part = RepeatabilityOptions::CommonPart::OpenCv;
  const RepeatabilityResult ours = evaluate_repeatability(k1, k3, g.H, g.g1.size(), g.g3.size(), opt);
  RecordProperty("opencv_repeatability", std::to_string(cv_rep));
  RecordProperty("featbench_repeatability", std::to_string(ours.repeatability));
  RecordProperty("opencv_correspondences", std::to_string(cv_corr));
  RecordProperty("featbench_correspondences", std::to_string(ours.correspondences));
  // Exact vs grid-sampled overlap: at most 1% of correspondences (or 2) may
  // differ; repeatability within 0.01.
  EXPECT_NEAR(ours.correspondences, cv_corr, std::max(2.0, 0.01 * cv_corr))
      << "featbench " << ours.correspondences << " vs OpenCV " << cv_corr;
  EXPECT_NEAR(ours.repeatability, cv_rep, 0.01);

  // The VGG common part drops image-1 regions that leave image 2: fewer regions, never more.
  const RepeatabilityResult vgg = evaluate_repeatability(k1, k3, g.H, g.g1.size(), g.g3.size());
  EXPECT_LE(vgg.n_a_common, ours.n_a_common);
  EXPECT_LE(vgg.correspondences, ours.correspondences);
}

INSTANTIATE_TEST_SUITE_P(Graffiti, OpenCvEvaluation,
                         ::testing::Values(AgreementCase{"sift.opencv", {{"nfeatures", 1500}}},
                                           AgreementCase{"orb.opencv", {{"nfeatures", 800}}},
                                           AgreementCase{"harris", {{"threshold_mode", "top-n"}, {"top_n", 1000}}}),
                         [](const auto& info) { return fbtest::param_name(info.param.detector); });

}  // namespace
