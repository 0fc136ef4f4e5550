#include "datasets/transforms3d.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <random>
#include <unordered_map>

#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3f centroid(const Cloud& c) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const auto& p : c.points) s += p.cast<double>();
  return (s / std::max<size_t>(1, c.size())).cast<float>();
}

float extent(const Cloud& c) {
  Eigen::Vector3f lo = c.points[0], hi = c.points[0];
  for (const auto& p : c.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

TransformedCloud subset(const Cloud& c, const std::vector<int>& keep) {
  TransformedCloud out;
  for (int k : keep) {
    out.cloud.points.push_back(c.points[k]);
    if (c.has_normals()) out.cloud.normals.push_back(c.normals[k]);
    out.source.push_back(k);
  }
  return out;
}

using Fn = std::function<TransformedCloud(const Cloud&, double, double, std::uint64_t)>;

class Lambda final : public Transform3D {
 public:
  explicit Lambda(Fn f) : f_(std::move(f)) {}
  TransformedCloud apply(const Cloud& c, double level, double mr, std::uint64_t seed) const override {
    if (c.size() == 0) return {};
    return f_(c, level, mr, seed);
  }

 private:
  Fn f_;
};

void add(Registry& r, const std::string& name, const std::string& doc, LevelSpec level, ParamSchema params,
         std::function<Fn(const ParamSet&)> make) {
  ComponentInfo info;
  info.name = name;
  info.doc = doc;
  info.origin = "native";
  info.params = std::move(params);
  info.extra["level"] =
      json{{"unit", level.unit}, {"min", level.min}, {"max", level.max}, {"identity", level.identity}};
  r.add<Transform3D>(info, [make](const ParamSet& p) { return std::make_unique<Lambda>(make(p)); });
}

struct PartialViewOptions {
  double elevation = 30.0;
  double distance = 3.0;
};

const ParamBinding<PartialViewOptions>& partial_view_params() {
  using O = PartialViewOptions;
  static const auto b =
      ParamBinding<O>()
          .number("elevation", &O::elevation, -89.0, 89.0, "elevation of the viewpoint above the xy plane (degrees)")
          .number("distance", &O::distance, 1.2, 100.0, "viewpoint distance from the centroid, in cloud extents");
  return b;
}

}  // namespace

Eigen::Vector3f view_point(const Cloud& c, double azimuth_deg, double elevation_deg, double distance) {
  const double az = azimuth_deg * kPi / 180.0, el = elevation_deg * kPi / 180.0;
  const Eigen::Vector3f dir(static_cast<float>(std::cos(el) * std::cos(az)),
                            static_cast<float>(std::cos(el) * std::sin(az)), static_cast<float>(std::sin(el)));
  return centroid(c) + dir * static_cast<float>(distance * extent(c));
}

Eigen::Matrix4f random_rigid(const Cloud& c, double degrees, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> N(0, 1);
  // One draw per statement: argument order is unspecified in C++ (GCC right
  // to left, clang left to right); the order kept is GCC's, so its numbers
  // did not change.
  auto draw3 = [&] {
    const float z = N(rng);
    const float y = N(rng);
    const float x = N(rng);
    return Eigen::Vector3f(x, y, z);
  };
  Eigen::Vector3f axis = draw3();
  axis.normalize();
  Eigen::Vector3f shift = draw3();
  // The shift grows with the angle (1/10 of the extent at 180 deg), so level 0 is the exact identity.
  shift = shift.normalized() * 0.1f * extent(c) * static_cast<float>(degrees / 180.0);
  const Eigen::Matrix3f R = Eigen::AngleAxisf(static_cast<float>(degrees * kPi / 180.0), axis).toRotationMatrix();
  const Eigen::Vector3f m = centroid(c);
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = m - R * m + shift;
  return T;
}

void register_transforms3d(Registry& r) {
  add(r, "rigid",
      "random rigid motion about the centroid (level = rotation angle; random axis; shift up to 1/10 extent, 0 at "
      "level 0)",
      {"degrees", 0, 180, 0}, {}, [](const ParamSet&) -> Fn {
        return [](const Cloud& c, double level, double, std::uint64_t seed) {
          TransformedCloud out;
          out.T = random_rigid(c, level, seed);
          const Eigen::Matrix3f R = out.T.topLeftCorner<3, 3>();
          const Eigen::Vector3f t = out.T.topRightCorner<3, 1>();
          for (size_t i = 0; i < c.size(); ++i) {
            out.cloud.points.push_back(R * c.points[i] + t);
            if (c.has_normals()) out.cloud.normals.push_back(R * c.normals[i]);
            out.source.push_back(static_cast<int>(i));
          }
          return out;
        };
      });
  add(r, "noise3d", "isotropic Gaussian noise on coordinates (level = sigma in mesh resolutions), seeded",
      {"mesh_resolutions", 0, 10, 0}, {}, [](const ParamSet&) -> Fn {
        return [](const Cloud& c, double level, double mr, std::uint64_t seed) {
          std::mt19937_64 rng(seed);
          std::normal_distribution<float> N(0, static_cast<float>(level * mr));
          TransformedCloud out = subset(c, [&] {
            std::vector<int> all(c.size());
            for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
            return all;
          }());
          for (auto& p : out.cloud.points) {
            const float z = N(rng);  // sequenced, in GCC's order (see random_rigid)
            const float y = N(rng);
            const float x = N(rng);
            p += Eigen::Vector3f(x, y, z);
          }
          return out;
        };
      });
  add(r, "voxel",
      "voxel-grid downsampling, keeping in each voxel the point nearest its centroid (level = leaf in mesh "
      "resolutions)",
      {"mesh_resolutions", 1, 20, 1}, {}, [](const ParamSet&) -> Fn {
        return [](const Cloud& c, double level, double mr, std::uint64_t) {
          const double leaf = level * mr;
          struct Acc {
            Eigen::Vector3d sum = Eigen::Vector3d::Zero();
            std::vector<int> idx;
          };
          std::map<std::tuple<long, long, long>, Acc> vox;  // ordered: deterministic
          for (size_t i = 0; i < c.size(); ++i) {
            const auto& p = c.points[i];
            auto& a = vox[{static_cast<long>(std::floor(p.x() / leaf)), static_cast<long>(std::floor(p.y() / leaf)),
                           static_cast<long>(std::floor(p.z() / leaf))}];
            a.sum += p.cast<double>();
            a.idx.push_back(static_cast<int>(i));
          }
          std::vector<int> keep;
          for (const auto& [k, a] : vox) {
            const Eigen::Vector3f m = (a.sum / a.idx.size()).cast<float>();
            int best = a.idx[0];
            for (int i : a.idx)
              if ((c.points[i] - m).squaredNorm() < (c.points[best] - m).squaredNorm()) best = i;
            keep.push_back(best);
          }
          std::sort(keep.begin(), keep.end());
          return subset(c, keep);
        };
      });
  add(r, "decimate", "random decimation, seeded (level = fraction of points kept)", {"fraction", 0.01, 1, 1}, {},
      [](const ParamSet&) -> Fn {
        return [](const Cloud& c, double level, double, std::uint64_t seed) {
          std::mt19937_64 rng(seed);
          std::uniform_real_distribution<double> U(0, 1);
          std::vector<int> keep;
          for (size_t i = 0; i < c.size(); ++i)
            if (U(rng) < level) keep.push_back(static_cast<int>(i));
          return subset(c, keep);
        };
      });
  add(r, "outliers", "uniform outliers in the bounding box, seeded (level = outliers per original point)",
      {"fraction", 0, 2, 0}, {}, [](const ParamSet&) -> Fn {
        return [](const Cloud& c, double level, double, std::uint64_t seed) {
          std::vector<int> all(c.size());
          for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
          TransformedCloud out = subset(c, all);
          Eigen::Vector3f lo = c.points[0], hi = c.points[0];
          for (const auto& p : c.points) {
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
          }
          std::mt19937_64 rng(seed);
          std::uniform_real_distribution<float> U(0, 1);
          const size_t n = static_cast<size_t>(std::lround(level * c.size()));
          for (size_t k = 0; k < n; ++k) {
            const float z = U(rng);  // sequenced, in GCC's order (see random_rigid)
            const float y = U(rng);
            const float x = U(rng);
            out.cloud.points.push_back(lo + Eigen::Vector3f(x, y, z).cwiseProduct(hi - lo));
            if (c.has_normals()) out.cloud.normals.push_back(Eigen::Vector3f::Constant(std::nanf("")));
            out.source.push_back(-1);
          }
          return out;
        };
      });
  {
    add(r, "partial-view",
        "points visible from a viewpoint (level = its azimuth in degrees): facing it and not hidden in a depth buffer "
        "of 3 mesh resolutions",
        {"degrees", -360, 360, 0}, partial_view_params().schema(), [](const ParamSet& ps) -> Fn {
          const PartialViewOptions o = partial_view_params().decode(ps);
          const double elev = o.elevation, dist = o.distance;
          return [elev, dist](const Cloud& c, double level, double mr, std::uint64_t) {
            const Eigen::Vector3f vp = view_point(c, level, elev, dist);
            const Eigen::Vector3f dir = (vp - centroid(c)).normalized();
            // Orthographic depth buffer along -dir.
            Eigen::Vector3f u = dir.unitOrthogonal(), v = dir.cross(u);
            const double cell = 3.0 * mr;
            std::unordered_map<long long, float> zbuf;
            auto key = [&](const Eigen::Vector3f& p) {
              const long long a = static_cast<long long>(std::floor(u.dot(p) / cell));
              const long long b = static_cast<long long>(std::floor(v.dot(p) / cell));
              return a * 1000003LL + b;
            };
            for (const auto& p : c.points) {
              const float depth = (vp - p).dot(dir);
              auto [it, ins] = zbuf.emplace(key(p), depth);
              if (!ins) it->second = std::min(it->second, depth);
            }
            std::vector<int> keep;
            for (size_t i = 0; i < c.size(); ++i) {
              const auto& p = c.points[i];
              if (c.has_normals() && c.normals[i].allFinite() && c.normals[i].dot(vp - p) <= 0) continue;
              if ((vp - p).dot(dir) <= zbuf[key(p)] + 2.0 * mr) keep.push_back(static_cast<int>(i));
            }
            return subset(c, keep);
          };
        });
  }
}

}  // namespace fb
