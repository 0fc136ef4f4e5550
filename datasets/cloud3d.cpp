#include "datasets/cloud3d.hpp"

#include <Eigen/Geometry>  // cross(): declared in Core, defined here

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <sys/stat.h>

#include "datasets/images2d.hpp"
#include "harness/core/paths.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/options.hpp"
#include "harness/core/util.hpp"
#include "harness/core/registry.hpp"

namespace fb {

double check_cloud(const Cloud& c, const std::string& where) {
  std::vector<Eigen::Vector3f> pts = c.points;
  auto less = [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() != b.y() ? a.y() < b.y() : a.z() < b.z();
  };
  std::sort(pts.begin(), pts.end(), less);
  bool all_duplicated = true;  // every point has an exact copy
  for (size_t i = 0, j = 0; i < pts.size(); i = j) {
    for (j = i + 1; j < pts.size() && pts[j] == pts[i];) ++j;
    if (j - i == 1) all_duplicated = false;
  }
  const size_t distinct = static_cast<size_t>(std::unique(pts.begin(), pts.end()) - pts.begin());
  if (distinct < kMinDistinctPoints)
    throw InputError(where, "fewer than " + std::to_string(kMinDistinctPoints) + " distinct points (" +
                                std::to_string(c.size()) + " point(s), " + std::to_string(distinct) + " distinct)" +
                                (distinct == 1 && c.size() > 1 ? ": all points coincide" : ""));
  for (size_t i = 0; i < c.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!(std::fabs(c.points[i][k]) <= kMaxCloudCoordinate)) {
        std::ostringstream os;
        os << "point " << i + 1 << ": coordinate " << c.points[i][k] << " is beyond +-" << kMaxCloudCoordinate;
        throw InputError(where, os.str());
      }
  const double mr = mesh_resolution(c);
  if (!std::isfinite(mr) || mr < kMinMeshResolution) {
    std::ostringstream os;
    os << "mesh resolution (mean distance to the nearest other point) is " << mr;
    if (mr == 0 && all_duplicated) os << ": every point has an exact duplicate";
    else
      os << "; it must be finite and at least " << kMinMeshResolution
         << " (points too close together for float precision)";
    throw InputError(where, os.str());
  }
  return mr;
}

const char* to_string(Shape3D s) {
  switch (s) {
    case Shape3D::Plane: return "plane";
    case Shape3D::Sphere: return "sphere";
    case Shape3D::Cylinder: return "cylinder";
    case Shape3D::Box: return "box";
    case Shape3D::Torus: return "torus";
    case Shape3D::Scene: return "scene";
  }
  return "?";
}

namespace {

constexpr float kPi = 3.14159265358979f;

void add_plane(Cloud& c, std::mt19937_64& rng, int n, Eigen::Vector3f o, Eigen::Vector3f u, Eigen::Vector3f v) {
  std::uniform_real_distribution<float> U(0, 1);
  const Eigen::Vector3f nrm = u.cross(v).normalized();
  for (int i = 0; i < n; ++i) {
    // One draw per statement (argument and operand order is unspecified in
    // C++); the order kept is GCC's, so its numbers did not change.
    const float tv = U(rng);
    const float tu = U(rng);
    c.points.push_back(o + tu * u + tv * v);
    c.normals.push_back(nrm);
  }
}

void add_sphere(Cloud& c, std::mt19937_64& rng, int n, Eigen::Vector3f ctr, float r) {
  std::normal_distribution<float> N(0, 1);
  for (int i = 0; i < n; ++i) {
    const float dz = N(rng);  // sequenced, in GCC's (former) order: see add_plane
    const float dy = N(rng);
    const float dx = N(rng);
    Eigen::Vector3f d(dx, dy, dz);
    d.normalize();
    c.points.push_back(ctr + r * d);
    c.normals.push_back(d);
  }
}

void add_cylinder(Cloud& c, std::mt19937_64& rng, int n, Eigen::Vector3f base, float r, float h) {
  std::uniform_real_distribution<float> U(0, 1);
  for (int i = 0; i < n; ++i) {
    const float a = 2 * kPi * U(rng);
    const Eigen::Vector3f d(std::cos(a), std::sin(a), 0);
    c.points.push_back(base + r * d + Eigen::Vector3f(0, 0, h * U(rng)));
    c.normals.push_back(d);
  }
}

void add_box(Cloud& c, std::mt19937_64& rng, int n, Eigen::Vector3f lo, Eigen::Vector3f size) {
  // Faces sampled in proportion to their area.
  const float ax = size.y() * size.z(), ay = size.x() * size.z(), az = size.x() * size.y();
  const float total = 2 * (ax + ay + az);
  const Eigen::Vector3f X(size.x(), 0, 0), Y(0, size.y(), 0), Z(0, 0, size.z());
  auto k = [&](float a) { return std::max(1, static_cast<int>(std::lround(n * a / total))); };
  add_plane(c, rng, k(az), lo, Y, X);      // bottom, normal -z
  add_plane(c, rng, k(az), lo + Z, X, Y);  // top, +z
  add_plane(c, rng, k(ay), lo, X, Z);      // front, -y
  add_plane(c, rng, k(ay), lo + Y, Z, X);  // back, +y
  add_plane(c, rng, k(ax), lo, Z, Y);      // left, -x
  add_plane(c, rng, k(ax), lo + X, Y, Z);  // right, +x
}

void add_torus(Cloud& c, std::mt19937_64& rng, int n, Eigen::Vector3f ctr, float R, float r) {
  // Rejection sampling for uniform area density (density proportional to R + r cos v).
  std::uniform_real_distribution<float> U(0, 1);
  int made = 0;
  while (made < n) {
    const float u = 2 * kPi * U(rng), v = 2 * kPi * U(rng);
    if (U(rng) * (R + r) > R + r * std::cos(v)) continue;
    const Eigen::Vector3f d(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
    c.points.push_back(ctr + Eigen::Vector3f((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
                                             r * std::sin(v)));
    c.normals.push_back(d);
    ++made;
  }
}

}  // namespace

Cloud synthetic_shape(Shape3D s, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Cloud c;
  switch (s) {
    case Shape3D::Plane: add_plane(c, rng, n, {-0.5f, -0.5f, 0}, {1, 0, 0}, {0, 1, 0}); break;
    case Shape3D::Sphere: add_sphere(c, rng, n, {0, 0, 0}, 0.5f); break;
    case Shape3D::Cylinder: add_cylinder(c, rng, n, {0, 0, -0.5f}, 0.3f, 1.0f); break;
    case Shape3D::Box: add_box(c, rng, n, {-0.4f, -0.3f, -0.2f}, {0.8f, 0.6f, 0.4f}); break;
    case Shape3D::Torus: add_torus(c, rng, n, {0, 0, 0}, 0.4f, 0.15f); break;
    case Shape3D::Scene: {
      // A small scene: a ground plane with a box, a sphere, a cylinder and a torus on it.
      add_plane(c, rng, n * 3 / 10, {-1, -1, 0}, {2, 0, 0}, {0, 2, 0});
      add_box(c, rng, n / 5, {-0.8f, -0.7f, 0}, {0.5f, 0.4f, 0.3f});
      add_sphere(c, rng, n / 6, {0.4f, 0.4f, 0.25f}, 0.25f);
      add_cylinder(c, rng, n / 6, {0.5f, -0.5f, 0}, 0.15f, 0.5f);
      add_torus(c, rng, n - static_cast<int>(c.size()), {-0.4f, 0.5f, 0.1f}, 0.25f, 0.08f);
      break;
    }
  }
  return c;
}

namespace {

class Shapes3D final : public CloudDataset {
 public:
  Shapes3D(std::vector<Shape3D> shapes, int n) : shapes_(std::move(shapes)), n_(n) {}
  size_t count() const override { return shapes_.size(); }
  Footprint footprint() const override {
    Footprint f;
    f.cloud_points = n_;
    f.bytes = static_cast<double>(shapes_.size()) * n_ * 2 * sizeof(float) * 3;  // points and normals
    return f;
  }
  std::vector<CloudItem> load(std::uint64_t seed) const override {
    std::vector<CloudItem> out;
    for (size_t i = 0; i < shapes_.size(); ++i) {
      CloudItem it;
      it.id = to_string(shapes_[i]);
      it.cloud = synthetic_shape(shapes_[i], n_, seed * 0x9E3779B97F4A7C15ULL + i + 1);
      it.object = static_cast<int>(shapes_[i]);
      it.mesh_resolution = mesh_resolution(it.cloud);
      out.push_back(std::move(it));
    }
    return out;
  }

 private:
  std::vector<Shape3D> shapes_;
  int n_;
};

class OpenCvDocScans final : public CloudDataset {
 public:
  OpenCvDocScans(std::vector<std::string> files, int max_points) : files_(std::move(files)), max_points_(max_points) {}
  size_t count() const override { return files_.size(); }
  Footprint footprint() const override {
    Footprint f;
    f.cloud_points = max_points_;  // 0: every point of the scans opencv-doc ships (at most 200k)
    f.bytes = static_cast<double>(files_.size()) * f.cloud_points * 24;
    return f;
  }
  // Reads every file in full (the header, every value, the cloud's limits):
  // the scans are small, and a bad value found here fails `validate`, not a
  // task minutes into the run.
  void check() const override {
    for (const auto& f : files_) {
      const std::string p = path(f);
      struct stat st;
      if (::stat(p.c_str(), &st) != 0) throw InputError(p, "point cloud not found (install Debian's opencv-doc)");
      size_t dropped = 0;
      load_cloud_file(p, &dropped);
    }
  }
  std::vector<CloudItem> load(std::uint64_t seed) const override {
    std::vector<CloudItem> out;
    for (size_t i = 0; i < files_.size(); ++i) {
      CloudItem it;
      const std::string p = path(files_[i]);
      it.cloud = load_cloud_file(p, &it.dropped);
      const bool decimated = max_points_ > 0 && static_cast<int>(it.cloud.size()) > max_points_;
      if (decimated) {
        // Seeded random decimation to max_points.
        std::mt19937_64 rng(seed + i);
        std::vector<int> idx(it.cloud.size());
        for (size_t k = 0; k < idx.size(); ++k) idx[k] = static_cast<int>(k);
        std::shuffle(idx.begin(), idx.end(), rng);
        idx.resize(static_cast<size_t>(max_points_));
        std::sort(idx.begin(), idx.end());
        Cloud d;
        for (int k : idx) {
          d.points.push_back(it.cloud.points[k]);
          if (it.cloud.has_normals()) d.normals.push_back(it.cloud.normals[k]);
        }
        it.cloud = std::move(d);
      }
      it.id = path_stem(files_[i]);
      it.object = 100 + static_cast<int>(i);
      // A decimated cloud is not the file's: features computed elsewhere on
      // the file would index other points, so it counts as generated.
      if (!decimated) it.path = p;
      it.mesh_resolution =
          check_cloud(it.cloud, decimated ? p + " (decimated to " + std::to_string(it.cloud.size()) + " points)" : p);
      out.push_back(std::move(it));
    }
    return out;
  }

 private:
  static std::string path(const std::string& f) { return data_path("", f); }
  std::vector<std::string> files_;
  int max_points_;
};

// The names of the shapes3d parameter 'shapes' (a comma-separated list of them).
const EnumTable<Shape3D>& shape_names() {
  static const EnumTable<Shape3D> t{{"plane", Shape3D::Plane},       {"sphere", Shape3D::Sphere},
                                    {"cylinder", Shape3D::Cylinder}, {"box", Shape3D::Box},
                                    {"torus", Shape3D::Torus},       {"scene", Shape3D::Scene}};
  return t;
}
const Shape3D* find_shape(const std::string& name) {
  for (const auto& [n, s] : shape_names())
    if (n == name) return &s;
  return nullptr;
}

struct Shapes3DOptions {
  std::string shapes = "box,torus,scene";  // comma-separated names of shape_names()
  int points = 6000;
};

const ParamBinding<Shapes3DOptions>& shapes3d_params() {
  using O = Shapes3DOptions;
  static const auto b = ParamBinding<O>()
                            .text("shapes", &O::shapes, "comma-separated: plane, sphere, cylinder, box, torus, scene")
                            .integer("points", &O::points, 100, 5000000, "points per shape");
  return b;
}

struct OpenCvDocScansOptions {
  std::string files = "viz/data/bunny.ply,surface_matching/data/parasaurolophus_6700.ply";  // comma-separated
  int max_points = 20000;
};

const ParamBinding<OpenCvDocScansOptions>& opencv_doc_scans_params() {
  using O = OpenCvDocScansOptions;
  static const auto b = ParamBinding<O>()
                            .text("files", &O::files, "comma-separated paths under examples/ (or absolute paths)")
                            .integer("max_points", &O::max_points, 0, 10000000,
                                     "seeded random decimation to at most this many points (0: all)");
  return b;
}

}  // namespace

void register_datasets3d(Registry& r) {
  {
    ComponentInfo i;
    i.name = "shapes3d";
    i.doc = "seeded synthetic shapes with analytic normals: plane, sphere, cylinder, box, torus, scene";
    i.origin = "native";
    i.params = shapes3d_params().schema();
    i.check = [](const ParamSet& p, const std::string& path) {
      const auto names = split_list(p.get_string("shapes"));
      if (names.empty()) throw InputError(path + ".shapes", "no shape named");
      for (const auto& n : names)
        if (!find_shape(n))
          throw InputError(path + ".shapes", "unknown shape '" + n + "' (plane, sphere, cylinder, box, torus, scene)");
    };
    r.add<CloudDataset>(i, [](const ParamSet& p) {
      const Shapes3DOptions o = shapes3d_params().decode(p);
      std::vector<Shape3D> s;
      for (const auto& n : split_list(o.shapes)) {
        const Shape3D* shape = find_shape(n);  // info.check has rejected unknown names
        if (!shape) precondition_failed("shapes3d: unknown shape '" + n + "'");
        s.push_back(*shape);
      }
      return std::make_unique<Shapes3D>(s, o.points);
    });
  }
  {
    ComponentInfo i;
    i.name = "opencv-doc-3d";
    i.doc = "real scans shipped by Debian's opencv-doc: the Stanford bunny and the surface_matching PLY files";
    i.origin = "opencv-doc";
    i.params = opencv_doc_scans_params().schema();
    i.check = [](const ParamSet& p, const std::string& path) {
      if (split_list(p.get_string("files")).empty()) throw InputError(path + ".files", "no file named");
      const int m = p.get_int("max_points");
      if (m > 0 && m < static_cast<int>(kMinDistinctPoints))
        throw InputError(path + ".max_points", "max_points " + std::to_string(m) + ": 0 (all points) or at least " +
                                                   std::to_string(kMinDistinctPoints));
    };
    r.add<CloudDataset>(i, [](const ParamSet& p) {
      const OpenCvDocScansOptions o = opencv_doc_scans_params().decode(p);
      return std::make_unique<OpenCvDocScans>(split_list(o.files), o.max_points);
    });
  }
}

}  // namespace fb
