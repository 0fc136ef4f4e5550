// A user's own components, built outside featbench against its installed
// package: a Shi-Tomasi "good features to track" detector (Shi & Tomasi,
// CVPR 1994, through cv::goodFeaturesToTrack) and a descriptor of the
// user's own (a normalised 8x8 grid of mean intensities over the keypoint's
// region: a deliberately simple baseline).
#include <featbench/featbench.hpp>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <memory>

#include "own_components.hpp"

namespace {

struct ShiTomasiOptions {
  int max_corners = 1000;
  double quality = 0.01;     // relative to the strongest corner
  double min_distance = 5;   // px
  int block_size = 3;        // px
  double keypoint_size = 12; // diameter reported (px)
};

const fb::ParamBinding<ShiTomasiOptions>& shi_tomasi_params() {
  using O = ShiTomasiOptions;
  static const auto b = fb::ParamBinding<O>()
                            .integer("max_corners", &O::max_corners, 1, 1000000, "strongest corners kept")
                            .number("quality", &O::quality, 1e-6, 1.0, "minimum eigenvalue relative to the best")
                            .number("min_distance", &O::min_distance, 0.0, 1000.0, "minimum corner distance (px)")
                            .integer("block_size", &O::block_size, 2, 31, "window of the structure tensor (px)")
                            .number("keypoint_size", &O::keypoint_size, 1.0, 256.0, "keypoint diameter (px)");
  return b;
}

class ShiTomasi final : public fb::Detector2D {
 public:
  explicit ShiTomasi(ShiTomasiOptions o) : o_(o) {}
  bool provides_scale() const override { return false; }
  bool provides_orientation() const override { return false; }

 protected:
  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override {
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(gray8, corners, o_.max_corners, o_.quality, o_.min_distance, cv::noArray(),
                            o_.block_size, false);
    cv::Mat eig;
    cv::cornerMinEigenVal(gray8, eig, o_.block_size);
    std::vector<cv::KeyPoint> out;
    for (const auto& c : corners)
      out.emplace_back(c, static_cast<float>(o_.keypoint_size), -1.f,
                       eig.at<float>(cvRound(c.y), cvRound(c.x)));
    return out;
  }

 private:
  ShiTomasiOptions o_;
};

struct GridOptions {
  int cells = 8;
};

const fb::ParamBinding<GridOptions>& grid_params() {
  static const auto b = fb::ParamBinding<GridOptions>().integer("cells", &GridOptions::cells, 2, 16,
                                                                "grid cells per side");
  return b;
}

class MeanGrid final : public fb::Descriptor2D {
 public:
  explicit MeanGrid(GridOptions o) : o_(o) {}
  fb::DistanceType distance() const override { return fb::DistanceType::L2; }
  double default_threshold() const override { return 0.5; }

 protected:
  fb::Described describe(const cv::Mat& gray8, const std::vector<cv::KeyPoint>& kps) const override {
    fb::Described out;
    const int n = o_.cells;
    std::vector<float> rows;
    for (const auto& k : kps) {
      const float r = k.size / 2;
      const cv::Rect box(cvFloor(k.pt.x - r), cvFloor(k.pt.y - r), cvCeil(2 * r) + 1, cvCeil(2 * r) + 1);
      if (box.x < 0 || box.y < 0 || box.br().x > gray8.cols || box.br().y > gray8.rows) {
        ++out.rejected_border;
        continue;
      }
      cv::Mat cells;
      cv::resize(gray8(box), cells, cv::Size(n, n), 0, 0, cv::INTER_AREA);
      cells.convertTo(cells, CV_32F);
      cv::Scalar mean, sd;
      cv::meanStdDev(cells, mean, sd);
      if (sd[0] <= 0) {
        ++out.rejected_flat;
        continue;
      }
      cells = (cells - mean[0]) / (sd[0] * n);  // unit L2 norm
      out.keypoints.push_back(k);
      rows.insert(rows.end(), cells.begin<float>(), cells.end<float>());
    }
    out.descriptors = cv::Mat(static_cast<int>(out.keypoints.size()), n * n, CV_32F);
    if (!rows.empty()) std::copy(rows.begin(), rows.end(), out.descriptors.ptr<float>());
    return out;
  }

 private:
  GridOptions o_;
};

}  // namespace

void add_own_components(fb::Registry& r) {
  {
    fb::ComponentInfo i;
    i.name = "shi-tomasi";
    i.doc = "Shi-Tomasi good features to track (cv::goodFeaturesToTrack), the example's own detector";
    i.origin = "example";
    i.params = shi_tomasi_params().schema();
    r.add<fb::Detector2D>(i, [](const fb::ParamSet& p) {
      return std::make_unique<ShiTomasi>(shi_tomasi_params().decode(p));
    });
  }
  {
    fb::ComponentInfo i;
    i.name = "mean-grid";
    i.doc = "normalised grid of mean intensities over the keypoint region, the example's own descriptor";
    i.origin = "example";
    i.params = grid_params().schema();
    r.add<fb::Descriptor2D>(i, [](const fb::ParamSet& p) { return std::make_unique<MeanGrid>(grid_params().decode(p)); });
  }
}
