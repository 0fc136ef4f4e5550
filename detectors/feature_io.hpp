#pragma once
// Features computed elsewhere, read from (and written to) files: keypoints or
// affine regions, optional scores and descriptors, per image; keypoint
// indices or coordinates and descriptor rows per cloud. Used by the
// features-from-files components (detectors/features_file.cpp,
// descriptors/features_file.cpp) and by the external-command components
// (README: Features from files).
//
// Every reader throws InputError naming the file and, where it can, the line
// or array and the problem, on one line (bad header, wrong counts, NaN or
// infinite values, a row whose descriptor dimension is not the declared one,
// a truncated file, an ellipse that is not positive definite).
//
// Coordinates are in featbench's (OpenCV's) convention: pixel centres at
// integers, the first pixel's centre at (0, 0). Oxford/VGG files use the same
// one: vlbenchmarks' writeFeatures.m subtracts 1 from MATLAB's 1-based
// coordinates before writing and readFramesFile.m adds it back on reading, so
// the numbers of an .aff file are read as they are, with no shift.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "detectors/detector2d.hpp"
#include "harness/core/source.hpp"

namespace fb {

enum class FeatureFormat {
  Auto,    // by extension: .aff/.haraff/.hesaff/.mser/... -> Oxford, .yml/.yaml/.json/.xml (.gz) -> OpenCV,
           // .npy, .npz; 3D: .txt -> Text, .npy, .npz
  Oxford,  // VGG affine region text: dimension line, count line, "u v a b c [descriptor...]" per region
  OpenCV,  // cv::FileStorage (YAML/JSON/XML) with "keypoints" (as cv::write) and optional "descriptors"
  Npy,     // one NumPy array: N x 2, N x 3 (scale) or N x 4 (scale, orientation) keypoints
  Npz,     // NumPy archive: "keypoints" (N x 2/3/4), optional "scores" (N), "descriptors" (N x D, float32 or uint8)
  Text,    // 3D: plain text, a header line "indices N D" or "points N D", then one row per keypoint
};

// How the columns of a keypoint array (a NumPy array, an OpenCV matrix)
// become cv::KeyPoint fields: x, y, then an optional scale and an optional
// orientation. Writers always write size (OpenCV's diameter) and degrees, the
// defaults, so what they write reads back unchanged.
struct KeypointColumns {
  // size = scale_to_size * the third column. 1: the column is OpenCV's
  // keypoint size (the diameter of the measured region, as cv::KeyPoint and
  // featbench write it); 2: it is a radius or a sigma (VLFeat's frames give
  // sigma, OpenCV's SIFT has size = 2 sigma).
  double scale_to_size = 1.0;
  // The size of keypoints given without a scale column (N x 2): 7 px, the
  // size OpenCV's FAST reports.
  double default_size = 7.0;
  // The fourth column in radians (else degrees, OpenCV's unit; -1 in degrees
  // is OpenCV's "no orientation").
  bool radians = false;
};

struct Features2D {
  Regions2D regions;    // keypoints (pt, size, angle, response) and affine shapes where the format gives them
  cv::Mat descriptors;  // empty, or one row per keypoint: CV_32F, or CV_8U
};

// Reads the features of one image. `format` Auto picks by extension.
// Oxford files give shapes (one per keypoint, size = the diameter of the
// circle of equal area, angle -1, response 0) and CV_32F descriptors;
// OpenCV files give every cv::KeyPoint field; NumPy arrays give x, y, size,
// angle (`columns`) and, in an .npz, response = "scores".
Features2D read_features2d(const std::string& path, FeatureFormat format = FeatureFormat::Auto,
                           const KeypointColumns& columns = {});
// Writes features in a format (Oxford, OpenCV, Npy, Npz); used by tests and
// by the external-command components to hand keypoints to a descriptor
// command. Oxford writes the shapes, or circles of diameter size when there
// are none; Npy writes the keypoints only (N x 3, or N x 4 when a keypoint has
// an orientation); Npz adds "scores" (the responses) and "descriptors"
// (deflated, as numpy.savez_compressed). Throws std::runtime_error naming the
// file when it cannot be written, PreconditionError for features that do not
// fit the format (descriptor rows != keypoints, an Npy with descriptors).
void write_features2d(const std::string& path, const Features2D& f, FeatureFormat format);

struct Features3D {
  std::vector<int> indices;             // keypoint indices into the cloud, or empty when given as coordinates
  std::vector<Eigen::Vector3f> points;  // keypoint coordinates, or empty when given as indices
  cv::Mat descriptors;                  // empty, or one CV_32F row per keypoint
  size_t size() const { return indices.empty() ? points.size() : indices.size(); }
};
// Text: "indices N D" or "points N D", then N rows of an index or "x y z",
// each followed by D descriptor values. Npy: N (or N x 1) integers =
// indices, N x 3 floats = coordinates. Npz: "keypoints" as the Npy, optional
// "descriptors" N x D (float32, float64 or uint8; read as CV_32F).
Features3D read_features3d(const std::string& path, FeatureFormat format = FeatureFormat::Auto);
void write_features3d(const std::string& path, const Features3D& f, FeatureFormat format);

// "aff", "opencv", "npy", "npz", "text", "auto". Throws InputError for any other.
FeatureFormat parse_feature_format(const std::string& name);
// The format a path's extension names (Auto when it names none).
FeatureFormat format_of_extension(const std::string& path);

// Path templates of the features-from-files components: {root}, {sequence}
// and {name} (InputSource), {path}, {dir} and {stem} (of the file the input
// was read from). check_feature_template throws InputError(where, ...) for an
// unknown variable or an unclosed brace; expand_feature_template throws
// InputError when the template needs the file of a generated input (its
// message points to `featbench export-images`).
void check_feature_template(const std::string& tmpl, const std::string& where);
bool template_needs_file(const std::string& tmpl);
std::string expand_feature_template(const std::string& tmpl, const std::string& root, const InputSource& source);

}  // namespace fb
