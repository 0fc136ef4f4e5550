// `lsh`: the local shape histogram of P. Agrawal, A. Nakazawa, H. Takemura,
// "MMM-classification of 3D range data", ICRA 2009 (seed 004), section III-A.
// Not locality-sensitive hashing.
//
// Around a point t with normal n, a cube of side s is split into d x d x d
// bins in the local frame of the paper's equation (1), built from n and the
// up vector u:
//   x = (n x u) x u,  y = n x u,  z = u  (each normalised),  origin t.
// The neighbours inside the cube are counted per bin and the counts divided by
// their total (a d^3-vector summing to 1). The frame keeps z vertical, so the
// descriptor is invariant to rotations about the vertical and deliberately
// not to tilt (the paper classifies ground, walls and trees by it).
//
// Degenerate frame: when n is (nearly) parallel to u (|n x u| < 1e-6, a
// horizontal surface), y is taken as u x e_x (or u x e_y when u is along e_x)
// and x = y x u. That is deterministic but fixes the azimuth to the world
// axes, so for exactly horizontal surfaces the histogram is not yaw invariant;
// the invariance test uses points whose normals are not vertical. A point with
// a non-finite normal, or no neighbour in its cube, gets an invalid
// descriptor. Computed in double precision so that bin assignment does not
// depend on rounding of the frame.
#include <Eigen/Geometry>  // cross(): declared in Core, defined here
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "descriptors/descriptor3d.hpp"
#include "harness/core/parallel.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

class Lsh final : public Descriptor3D {
 public:
  Lsh(double side, bool side_in_mr, int bins, Eigen::Vector3d up)
      : side_(side), side_in_mr_(side_in_mr), d_(bins), up_(up.normalized()) {}

  Described3D describe(const Cloud& surface, const std::vector<int>& kps, double mr) const override {
    if (!surface.has_normals()) precondition_failed("lsh needs normals");
    const double s = side_in_mr_ ? side_ * mr : side_;
    const double half = 0.5 * s;
    Described3D out;
    out.descriptors = cv::Mat::zeros(static_cast<int>(kps.size()), d_ * d_ * d_, CV_32F);
    out.valid.assign(kps.size(), 0);
    if (kps.empty()) return out;
    KdTree3 tree(surface.points);
    const Eigen::Vector3d u = up_;
    const Eigen::Vector3d ex = std::fabs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    // Keypoints in parallel: each row is written by one task, and a row's bins
    // are integer counts (exact in float whatever the order), so the result
    // does not depend on the thread count.
    fb::parallel_for(tbb::blocked_range<size_t>(0, kps.size(), 256), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t k = range.begin(); k < range.end(); ++k) {
        const Eigen::Vector3d n = surface.normals[kps[k]].cast<double>();
        if (!n.allFinite() || n.norm() < 1e-12) continue;
        Eigen::Vector3d y = n.normalized().cross(u);
        if (y.norm() < 1e-6) y = u.cross(ex);
        y.normalize();
        const Eigen::Vector3d x = y.cross(u).normalized();  // = (n x u) x u, normalised
        const Eigen::Vector3d t = surface.points[kps[k]].cast<double>();
        float* row = out.descriptors.ptr<float>(static_cast<int>(k));
        int count = 0;
        for (const auto& [j, d2] :
             tree.radius(surface.points[kps[k]], static_cast<float>(half * std::sqrt(3.0) * 1.0001), false)) {
          const Eigen::Vector3d q = surface.points[j].cast<double>() - t;
          const double a = q.dot(x) + half, b = q.dot(y) + half, c = q.dot(u) + half;
          if (a < 0 || b < 0 || c < 0 || a >= s || b >= s || c >= s) continue;
          const int ia = std::min(d_ - 1, static_cast<int>(a / s * d_));
          const int ib = std::min(d_ - 1, static_cast<int>(b / s * d_));
          const int ic = std::min(d_ - 1, static_cast<int>(c / s * d_));
          row[(ic * d_ + ib) * d_ + ia] += 1.f;
          ++count;
        }
        if (count == 0) continue;
        for (int i = 0; i < d_ * d_ * d_; ++i) row[i] /= static_cast<float>(count);
        out.valid[k] = 1;
      }
    });
    return out;
  }

 private:
  double side_;
  bool side_in_mr_;
  int d_;
  Eigen::Vector3d up_;
};

struct LshOptions {
  enum class Unit { MeshResolution, Absolute };
  enum class Axis { X, Y, Z };
  double side = 20.0;
  Unit side_unit = Unit::MeshResolution;
  int bins = 5;
  Axis up = Axis::Z;
};

const ParamBinding<LshOptions>& lsh_params() {
  using O = LshOptions;
  static const auto b =
      ParamBinding<O>()
          .number("side", &O::side, 0.001, 10000.0, "cube side s, in side_unit (the paper: 0.8 m)")
          .choice("side_unit", &O::side_unit,
                  EnumTable<O::Unit>{{"mesh_resolution", O::Unit::MeshResolution}, {"absolute", O::Unit::Absolute}},
                  "unit of side")
          .integer("bins", &O::bins, 1, 16, "d: bins per axis (descriptor length d^3)")
          .choice("up", &O::up, EnumTable<O::Axis>{{"x", O::Axis::X}, {"y", O::Axis::Y}, {"z", O::Axis::Z}},
                  "the up vector u");
  return b;
}

}  // namespace

void register_lsh(Registry& r) {
  ComponentInfo i;
  i.name = "lsh";
  i.doc = "local shape histogram of the MMM seed: d^3 bins of a cube in the (normal, up) frame (native)";
  i.origin = "native";
  i.params = lsh_params().schema();
  r.add<Descriptor3D>(i, [](const ParamSet& p) {
    using O = LshOptions;
    const O o = lsh_params().decode(p);
    const Eigen::Vector3d u = o.up == O::Axis::X   ? Eigen::Vector3d::UnitX()
                              : o.up == O::Axis::Y ? Eigen::Vector3d::UnitY()
                                                   : Eigen::Vector3d::UnitZ();
    return std::make_unique<Lsh>(o.side, o.side_unit == O::Unit::MeshResolution, o.bins, u);
  });
}

}  // namespace fb
