#pragma once
// The 3DMatch scene layout (Zeng et al., CVPR 2017; the geometric registration
// benchmark's test scenes): a folder of fragments `cloud_bin_<k>.ply`, a
// `gt.log` of the overlapping pairs and their ground-truth poses, and an
// optional `gt.info` of their 6x6 information matrices.
//
//   gt.log:  per pair, a line "i j n" (fragment indices and the number of
//            fragments of the scene), then 4 lines of the 4x4 pose;
//   gt.info: per pair, the same "i j n" line, then 6 lines of the 6x6 matrix.
//
// Convention (checked against the public 3DMatch benchmark scripts of
// 3DSmoothNet / PREDATOR, benchmark_utils.py: run_ransac(xyz_j, xyz_i) returns
// "parameters that transform point of point cloud 2 to the coordinate system
// of point cloud 1", and evaluate_registration scores inv(gt) @ pose): the pose
// of pair (i, j) maps fragment j into fragment i's frame, x_i = T x_j.
#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "datasets/cloud3d.hpp"

namespace fb {

struct FragmentPose {
  int i = 0, j = 0, n = 0;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  int line = 0;  // of its "i j n" line
};
// Reads a gt.log; throws InputError naming file:line for a malformed block, a
// pose that is not rigid (|R^T R - I| > 1e-4, det R <= 0, last row not 0 0 0 1),
// bad indices (negative, i == j, beyond n, n differing between blocks) or a
// pair listed twice.
std::vector<FragmentPose> read_gt_log(const std::string& path);
struct FragmentInfo {
  int i = 0, j = 0, n = 0;
  Eigen::Matrix<double, 6, 6> info;
  int line = 0;
};
// Reads a gt.info: throws InputError naming file:line for a malformed block
// or a matrix that is not symmetric with a positive info(0,0).
std::vector<FragmentInfo> read_gt_info(const std::string& path);

// featbench's own scene in that layout, for tests and the default suite: the
// synthetic "scene" shape (shapes3d; metres: a 2 m x 2 m floor with objects),
// `points` points, cut into `fragments` overlapping views (discs of radius
// 0.75 m in the floor plane, centres spread over 0.5 m along x), each stored in
// its own frame (a seeded random pose, rotation up to 180 deg, shift up to 1 m
// per axis). gt.log lists the pairs i < j <= i + 2 (their shared points are
// at least 40% of fragment j (tested), above 3DMatch's 30% overlap rule; fixed so that the
// case count is known before the scene is written), the pose exact (12
// significant digits); gt.info the
// information matrix over those shared points in fragment j's frame
// (registration_information). Files are written to a temporary name then
// moved, so a half-written folder is never left under `dir`.
//
// Or cut from a real scan Debian ships (`source` names one of shipped_scans()):
// the scan read, scaled to metres (its file unit stated in the table),
// recentred on its centroid and, when it has more than `points` points,
// decimated to `points` by a seeded random draw; then cut into `fragments`
// overlapping slabs along its first principal axis (each 70% of the scan's
// extent along that axis, starts spread over the remaining 30%), each in its
// own frame under a seeded random pose as above. The same pairs, poses and
// gt.info as the synthetic cut.
struct FragmentSceneOptions {
  int fragments = 4;
  int points = 20000;
  bool write_info = true;
  std::uint64_t seed = 1;
  std::string source = "shapes";  // "shapes" or the name of a shipped scan
};

// A real scan a Debian package ships, by name.
struct ShippedScan {
  const char* name;
  const char* file;     // under opencv_doc_dir() (datasets/images2d.hpp)
  const char* package;  // the Debian package shipping it
  const char* unit;     // the file's length unit
  double to_metres;     // the scale applied (1 when the file is in metres)
};
const std::vector<ShippedScan>& shipped_scans();
// nullptr for an unknown name.
const ShippedScan* find_shipped_scan(const std::string& name);
std::string shipped_scan_path(const ShippedScan& s);
// Throws InputError naming `where` for an unknown name (listing the names) or
// the missing file and the package that ships it.
void check_scene_source(const std::string& source, const std::string& where);
// One line for the records: what the scene was cut from and its units.
std::string scene_origin(const FragmentSceneOptions& o);
class ParamSet;
// The same line for a fragments-3dmatch dataset's parameters; "" for a scene
// read from disk (not generate).
std::string fragments_scene_origin(const ParamSet& dataset_params);
// Also writes kSceneMarker (scene_marker(o)): the dataset reuses a folder
// only when it holds the scene of the same options and seed.
void write_3dmatch_scene(const std::string& dir, const FragmentSceneOptions& o);
constexpr const char* kSceneMarker = "featbench-scene.txt";
std::string scene_marker(const FragmentSceneOptions& o);

}  // namespace fb
