#pragma once
// Simulated outdoor range scans for the classification3d task, after the MMM
// seed (Agrawal, Nakazawa, Takemura, ICRA 2009, seed 004), section II:
//  - a seeded outdoor scene of labelled triangle meshes: ground (with slopes),
//    buildings (boxes), steps, cars, trees (trunk + canopy), persons; every
//    triangle carries its class and its instance id;
//  - a scanner like the paper's SICK on a turntable: a 2D laser rotated about
//    the vertical axis, scan lines at increasing rotation angle phi, beams at
//    elevation theta, range r with Gaussian noise and a maximum range; the
//    rays are cast against the scene with CGAL's AABB tree
//    (datasets/range_scan_cgal.cpp, the only translation unit with CGAL's
//    AABB headers);
//  - surface reconstruction as the paper does it: neighbouring points of
//    adjacent scan lines are joined into triangles, an edge longer than
//    max_edge is not joined; polygons carry adjacency (shared edges) and the
//    ground-truth class and instance of their points (majority).
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "harness/core/kind.hpp"
#include "harness/core/footprint.hpp"

namespace fb {

// Classes in the seed's table order.
enum ScanClass : int { kGround = 0, kTree, kBuilding, kStep, kCar, kPerson, kScanClasses };
const char* scan_class_name(int c);
std::vector<std::string> scan_class_names();
// Semantic3D's 8 classes (labels 1..8 of its .labels files, in order).
const std::vector<std::string>& semantic3d_class_names();
// Every class name a scanset3d dataset may use (per-class metric names are
// declared for these): the simulated scan classes, CGAL's b9 labels (ground,
// vegetation, roof), Semantic3D's and the ISPRS 3D Vaihingen benchmark's.
const std::vector<std::string>& labelled_class_vocabulary();

struct SceneMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> label, instance;  // per triangle
  int instances = 0;
};

struct SceneSpec {
  int buildings = 3, steps = 1, cars = 3, trees = 4, persons = 3;
  double extent = 30;  // objects within this distance of the scanner (m); ground is larger
};
// Seeded scene around the scanner at the origin (ground at z ~ 0).
SceneMesh make_scene(const SceneSpec& spec, std::uint64_t seed);

struct ScannerSpec {
  int lines = 360;                         // scan lines over 360 degrees of phi
  int beams = 60;                          // beams per line
  double theta_min = -40, theta_max = 50;  // beam elevation (degrees)
  double height = 1.2;                     // sensor height above z = 0 (m)
  double max_range = 40;                   // m
  double noise = 0.01;                     // range noise sigma (m)
};

// One scan: a lines x beams grid of returns (row-major, line-major).
struct RangeScan {
  int lines = 0, beams = 0;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3f> points;  // lines * beams; meaningful where hit
  std::vector<char> hit;
  std::vector<float> range;
  std::vector<int> label, instance;  // of the triangle hit (-1 where no return)
  int index(int line, int beam) const { return line * beams + beam; }
};

// Casts every beam against the scene with CGAL's AABB tree (first hit along
// the ray; misses and hits beyond max_range give no return), then adds range
// noise. Deterministic for a fixed seed. (datasets/range_scan_cgal.cpp)
RangeScan simulate_scan(const SceneMesh& scene, const ScannerSpec& spec, std::uint64_t seed);

// Nearest hit of each ray (origin, unit direction) against the mesh, or a
// negative distance where the ray misses. Exposed for tests.
std::vector<double> cast_rays(const SceneMesh& scene, const std::vector<Eigen::Vector3d>& origins,
                              const std::vector<Eigen::Vector3d>& dirs);

// The items a classifier labels: the polygons of a reconstructed scan, or,
// for a labelled point cloud read from disk (labelled-cloud), its points
// (then `triangles` is empty, every item's centroid is its point, and the
// adjacency is the symmetric k-nearest-neighbour graph).
struct ScanPolygons {
  std::vector<Eigen::Vector3f> points;            // the scan's returns (hit only)
  std::vector<std::array<int, 3>> triangles;      // indices into points (empty for a point cloud)
  std::vector<Eigen::Vector3f> centroid, normal;  // per item; normals face the sensor
  std::vector<int> label, instance;               // ground truth per item; -1: unlabelled / no instance
  std::vector<std::vector<int>> adjacency;        // polygons sharing an edge (or k-NN graph), sorted
  size_t size() const { return centroid.size(); }
  size_t edge_count() const;  // undirected adjacency edges
};

// Joins points (l, b), (l+1, b), (l, b+1), (l+1, b+1) of adjacent scan lines
// (line lines-1 is adjacent to line 0) into two triangles; a triangle with an
// edge longer than max_edge, or a vertex without return, is skipped.
ScanPolygons reconstruct(const RangeScan& scan, double max_edge);

struct ScanScene {
  std::string id;
  std::uint64_t seed = 0;
  ScanPolygons polygons;
};
// A file a dataset read, for the record's provenance.
struct ScanInputFile {
  std::string path;
  double bytes = 0;
  std::string sha256;  // lower-case hex (harness/core/sha256.hpp)
};
struct ScanSplit {
  std::vector<ScanScene> train, test;
  // Class i's name (labels index it; -1 is unlabelled: never trained on nor scored).
  std::vector<std::string> classes = scan_class_names();
  std::vector<ScanInputFile> files;  // empty for simulated scenes
  std::string unit = "polygons";     // what an item is, for messages: "polygons" or "points"
};

// Dataset kind "scanset3d": simulated scenes split into train and test by
// scene seed (simulated-scans), or a labelled point cloud from disk split in
// space (labelled-cloud, datasets/labelled_cloud.cpp).
class ScanDataset {
 public:
  virtual ~ScanDataset() = default;
  virtual ScanSplit load(std::uint64_t seed) const = 0;
  virtual Footprint footprint() const { return {}; }  // harness/core/footprint.hpp
  // Checks every file load() will read (throws InputError naming the file).
  virtual void check() const {}
};
template <>
struct Kind<ScanDataset> {
  static constexpr const char* name = "scanset3d";
  static constexpr const char* what = "range-scan dataset";
};

}  // namespace fb
