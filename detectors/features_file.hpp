#pragma once
// What the features-from-files components share (detectors/features_file.cpp:
// detector2d and detector3d `features.file`; descriptors/features_file.cpp:
// descriptor2d and descriptor3d `features.file`): the parameters that find an
// input's file (`path` template, `root`, `format`) and how a 3D file's
// keypoints become indices into the cloud. README: Features from files.
#include <string>
#include <vector>

#include "detectors/feature_io.hpp"
#include "harness/core/options.hpp"
#include "harness/core/source.hpp"
#include "harness/geometry/cloud3d.hpp"

namespace fb {

struct FeatureFileOptions {
  // {root} {sequence} {name} of the input; {path} {dir} {stem} of the file it was read from.
  std::string path = "{root}/{sequence}/{name}.npz";
  // The directory {root} stands for; a relative one is relative to the
  // working directory featbench runs in.
  std::string root = ".";
  FeatureFormat format = FeatureFormat::Auto;
  KeypointColumns columns;  // 2D arrays only
  double tolerance = 0.5;   // 3D coordinates: the largest distance to the nearest cloud point, in mesh resolutions
  // The file of `source` (throws InputError for a generated input when the template names its file).
  std::string file_for(const InputSource& source) const { return expand_feature_template(path, root, source); }
};

// path, root, format (auto/aff/opencv/npy/npz, or without npy when
// `with_npy` is false: an .npy holds no descriptors) and the keypoint
// columns (scale_to_size, default_size, angle_unit).
const ParamBinding<FeatureFileOptions>& feature_file_params_2d(bool with_npy);
// The 3D components' options: the same, with the default template naming a text file.
struct FeatureFile3DOptions : FeatureFileOptions {
  FeatureFile3DOptions() { path = "{root}/{sequence}/{name}.txt"; }
};
// path, root, format (auto/text/npy/npz), tolerance.
const ParamBinding<FeatureFile3DOptions>& feature_file_params_3d();
// The registry's cross-field check (info.check): a well-formed template.
void check_feature_file_params(const ParamSet& p, const std::string& path);

// A 3D file's keypoints as indices into `cloud`: indices checked against its
// size; coordinates mapped to the nearest cloud point, an InputError naming
// the file and row when that point is farther than tolerance * mesh_res.
// One index per file row, in file order (duplicates kept).
std::vector<int> cloud_indices(const Features3D& f, const Cloud& cloud, double mesh_res, double tolerance,
                               const std::string& file);

}  // namespace fb
