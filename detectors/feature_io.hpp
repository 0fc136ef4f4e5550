#pragma once
// Features computed elsewhere, read from (and written to) files: keypoints or
// affine regions, optional scores and descriptors, per image; keypoint
// indices or coordinates and descriptor rows per cloud. Used by the
// features-from-files components and by the external-command components
// (README: Adding your own component).
//
// Every reader throws InputError naming the file and, where it can, the line
// or array and the problem (bad header, wrong counts, NaN coordinates, a
// descriptor dimension that is not the declared one).
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "detectors/detector2d.hpp"

namespace fb {

enum class FeatureFormat {
  Auto,    // by extension: .aff/.haraff/.hesaff/... -> Oxford, .yml/.yaml/.json/.xml -> OpenCV, .npy, .npz
  Oxford,  // VGG affine region text: dimension line, count line, "u v a b c [descriptor...]" per region
  OpenCV,  // cv::FileStorage (YAML/JSON/XML) with "keypoints" (as cv::write) and optional "descriptors"
  Npy,     // one NumPy array: N x 2, N x 3 (scale) or N x 4 (scale, orientation) keypoints
  Npz,     // NumPy archive: "keypoints" (N x 2/3/4), optional "scores" (N), "descriptors" (N x D, float32 or uint8)
  Text,    // 3D: plain text, one row per keypoint
};

struct Features2D {
  Regions2D regions;    // keypoints (pt, size, angle, response) and affine shapes where the format gives them
  cv::Mat descriptors;  // empty, or one row per keypoint: CV_32F, or CV_8U
};

// Reads the features of one image. `format` Auto picks by extension.
Features2D read_features2d(const std::string& path, FeatureFormat format = FeatureFormat::Auto);
// Writes features in a format (Oxford, OpenCV, Npy, Npz); used by tests and
// by the external-command components to hand keypoints to a descriptor command.
void write_features2d(const std::string& path, const Features2D& f, FeatureFormat format);

struct Features3D {
  std::vector<int> indices;             // keypoint indices into the cloud, or empty when given as coordinates
  std::vector<Eigen::Vector3f> points;  // keypoint coordinates, or empty when given as indices
  cv::Mat descriptors;                  // empty, or one CV_32F row per keypoint
};
Features3D read_features3d(const std::string& path, FeatureFormat format = FeatureFormat::Auto);
void write_features3d(const std::string& path, const Features3D& f, FeatureFormat format);

// "aff", "opencv", "npy", "npz", "text", "auto".
FeatureFormat parse_feature_format(const std::string& name);

}  // namespace fb
