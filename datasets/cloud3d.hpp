#pragma once
// The 3D datasets: the checks and readers of point cloud files, the seeded
// generator of synthetic shapes with analytic normals, and the loaders. The
// cloud and kd-tree types are in harness/geometry/cloud3d.hpp.
#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "harness/core/kind.hpp"
#include "harness/geometry/cloud3d.hpp"
#include "harness/core/footprint.hpp"

namespace fb {

// Limits on a cloud read from a file (check_cloud): the 3D pipeline scales
// every radius by the mesh resolution and computes in float, so coordinates
// beyond +-kMaxCloudCoordinate (squared sums overflow) and a mesh resolution
// below kMinMeshResolution (squared distances underflow), zero (every point
// has a duplicate) or not finite are refused, as are clouds with fewer than
// kMinDistinctPoints distinct points.
constexpr double kMaxCloudCoordinate = 1e15;
constexpr double kMinMeshResolution = 1e-15;
constexpr size_t kMinDistinctPoints = 3;

// Checks a cloud against those limits; returns its mesh resolution. Throws
// InputError naming `where` (the file) otherwise.
double check_cloud(const Cloud& c, const std::string& where);

// What a point cloud file's header declares.
struct CloudFileInfo {
  std::string format;  // "PLY ascii", "PCD binary_compressed", ...
  size_t points = 0;
  bool has_normals = false;
};
// Reads and checks a PLY or PCD header (datasets/io3d_pcl.cpp): x, y and z
// present as single numbers of a known type, normals complete or absent,
// counts that the file's size can hold. Throws InputError naming the file and
// header line.
CloudFileInfo check_cloud_file(const std::string& path);

// Reads a PLY (ascii, binary little/big endian) or PCD (ascii, binary,
// binary_compressed) file: x, y, z of any numeric type (double and integer
// coordinates convert to float), normals when the file has nx, ny, nz
// (normal_x, ...). Throws InputError naming the file and line or point for a
// missing, truncated or malformed file, a token that is not a number of the
// declared type, data beyond what the header declares, or a cloud that fails
// check_cloud; non-finite points are dropped and counted in *dropped.
Cloud load_cloud_file(const std::string& path, size_t* dropped);

// A point cloud file's points with x, y, z as doubles (georeferenced LiDAR
// loses centimetres in float) and the named scalar point properties (e.g. a
// PLY's "label"), one value per point in file order; non-finite points are
// kept (the caller decides). The same reader and checks as load_cloud_file,
// but not check_cloud. Throws InputError naming the file and the missing
// property (listing those the header declares).
struct CloudColumns {
  std::vector<Eigen::Vector3d> xyz;
  std::vector<std::vector<double>> columns;  // [property][point]
};
CloudColumns load_cloud_columns(const std::string& path, const std::vector<std::string>& properties);

// Writes a cloud as a binary little-endian PLY (float x, y, z and, when the
// cloud has normals, nx, ny, nz; NaN normals as they are), the file an
// external command reads (datasets/cloud_write.cpp; load_cloud_file reads it
// back bit-identically). Throws std::runtime_error when it cannot be written.
void write_ply(const std::string& path, const Cloud& c);
// The same file's bytes: x, y, z (and nx, ny, nz when `normals` and the cloud
// has them), with `comment` in the header (export-images hashes them before writing).
std::string encode_ply(const Cloud& c, bool normals, const std::string& comment);

// Synthetic shapes with analytic normals, sampled uniformly by area, seeded.
enum class Shape3D { Plane, Sphere, Cylinder, Box, Torus, Scene };
const char* to_string(Shape3D s);
Cloud synthetic_shape(Shape3D s, int n_points, std::uint64_t seed);

struct CloudItem {
  std::string id;
  Cloud cloud;
  int object = 0;  // object identity (for recognition)
  double mesh_resolution = 0;
  size_t dropped = 0;  // non-finite points dropped when loading
  std::string path;    // the file it was read from; empty when generated
};

// A pair of items whose ground-truth motion the dataset defines (the gt.log of
// a 3DMatch scene): T maps item `source` (fragment j) into item `target`'s
// (fragment i's) frame; `info` is the pair's 6x6 information matrix (gt.info)
// when the dataset has one (harness/geometry/rigid.hpp: information_rmse).
struct CloudItemPair {
  int target = 0, source = 0;                             // indices into load()'s items
  int target_index = 0, source_index = 0, fragments = 0;  // i, j and n of gt.log
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  bool has_info = false;
  Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Zero();
  std::string scene;  // the scene folder's name
};

class CloudDataset {
 public:
  // True when the dataset defines its own pairs (item_pairs); the tasks then
  // take no transforms.
  virtual bool has_item_pairs() const { return false; }
  // The pairs, in the order the dataset lists them (reads its pair files;
  // throws InputError naming the file and line). Items as load() returns them.
  // `seed` is the one load() gets (a generated scene depends on it).
  virtual std::vector<CloudItemPair> item_pairs(std::uint64_t /*seed*/) const { return {}; }
  // How many pairs item_pairs lists (0 when its files cannot be read: check() says why).
  virtual size_t item_pair_count() const { return 0; }
  virtual ~CloudDataset() = default;
  // Checks every file load() will read (throws InputError naming the file);
  // called by `validate` and before a run starts.
  virtual void check() const {}
  virtual std::vector<CloudItem> load(std::uint64_t seed) const = 0;
  virtual size_t count() const = 0;
  // The largest cloud and the memory of the items (harness/core/footprint.hpp).
  virtual Footprint footprint() const { return {}; }
};

template <>
struct Kind<CloudDataset> {
  static constexpr const char* name = "dataset3d";
  static constexpr const char* what = "3D dataset";
};

}  // namespace fb
