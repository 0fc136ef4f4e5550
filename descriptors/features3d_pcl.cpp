// PCL wrappers for normals and 3D descriptors (R. B. Rusu's PFH/FPFH/VFH and
// Tombari's SHOT), as the PCL features tutorial (Dixon & Rusu 2011, seed 000)
// uses them: descriptors computed at keypoints with the whole cloud as the
// search surface. One of the few translation units that include PCL.
//   normals.pcl  PCA plane fit over a radius or the k nearest neighbours (one of the two).
//                Normals are oriented away from the cloud's centroid, which moves
//                with the cloud, so the sign survives rigid motions (PCL's default,
//                towards a fixed viewpoint at the origin, does not).
//   pfh.pcl      R. B. Rusu et al., "Aligning point cloud views using persistent feature histograms", IROS 2008 (125 bins)
//   fpfh.pcl     R. B. Rusu, N. Blodow, M. Beetz, "Fast point feature histograms (FPFH) for 3D registration", ICRA 2009 (33 bins).
//                PCL leaves the query point's own SPFH out of the weighted sum (PCL issue #1757); kept as PCL does it.
//   shot.pcl     F. Tombari, S. Salti, L. Di Stefano, "Unique signatures of histograms for local surface description", ECCV 2010 (352)
//   vfh.pcl      R. B. Rusu et al., "Fast 3D recognition and pose using the viewpoint feature histogram", IROS 2010 (308)
// Keypoints whose normal is not finite, or whose descriptor has a non-finite
// bin (too few neighbours), are marked invalid: PCL's estimators check xyz for
// NaN but not normals.
#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/pfh.h>
#include <pcl/features/shot.h>
#include <pcl/features/vfh.h>
#include <pcl/console/print.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cmath>

#include "descriptors/descriptor3d.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

// PCL prints warnings (unhandled PLY faces, NaN normals in SHOT neighbourhoods)
// to the console; featbench reports such cases itself.
[[maybe_unused]] const bool kQuietPcl = [] {
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  return true;
}();

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const Cloud& c) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  out->reserve(c.size());
  for (const auto& p : c.points) out->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return out;
}

pcl::PointCloud<pcl::Normal>::Ptr normals_to_pcl(const Cloud& c) {
  pcl::PointCloud<pcl::Normal>::Ptr out(new pcl::PointCloud<pcl::Normal>);
  out->reserve(c.size());
  for (const auto& n : c.normals) out->push_back(pcl::Normal(n.x(), n.y(), n.z()));
  return out;
}

class NormalsPcl final : public Normals3D {
 public:
  NormalsPcl(bool radius_mode, double radius_mr, int k) : radius_mode_(radius_mode), radius_mr_(radius_mr), k_(k) {}
  std::vector<Eigen::Vector3f> estimate(const Cloud& c, double mr) const override {
    auto pc = to_pcl(c);
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(pc);
    ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    if (radius_mode_) ne.setRadiusSearch(radius_mr_ * mr);
    else ne.setKSearch(k_);
    pcl::PointCloud<pcl::Normal> n;
    ne.compute(n);
    Eigen::Vector3f m = Eigen::Vector3f::Zero();
    for (const auto& p : c.points) m += p;
    m /= static_cast<float>(std::max<size_t>(1, c.size()));
    std::vector<Eigen::Vector3f> out(c.size());
    for (size_t i = 0; i < c.size(); ++i) {
      Eigen::Vector3f v(n[i].normal_x, n[i].normal_y, n[i].normal_z);
      if (v.allFinite() && v.dot(c.points[i] - m) < 0) v = -v;
      out[i] = v;
    }
    return out;
  }

 private:
  bool radius_mode_;
  double radius_mr_;
  int k_;
};

template <class Sig>
Described3D finish(const pcl::PointCloud<Sig>& out, int dims, const Cloud& surface, const std::vector<int>& kps,
                   const float* (*hist)(const Sig&)) {
  Described3D d;
  d.descriptors.create(static_cast<int>(kps.size()), dims, CV_32F);
  d.valid.assign(kps.size(), 1);
  for (size_t i = 0; i < kps.size(); ++i) {
    const float* h = hist(out[i]);
    float* row = d.descriptors.ptr<float>(static_cast<int>(i));
    bool ok = surface.normals[kps[i]].allFinite();
    for (int k = 0; k < dims; ++k) {
      row[k] = h[k];
      if (!std::isfinite(h[k])) ok = false;
    }
    if (!ok) {
      d.valid[i] = 0;
      for (int k = 0; k < dims; ++k) row[k] = 0;
    }
  }
  return d;
}

template <class Estimator, class Sig>
class PclLocal final : public Descriptor3D {
 public:
  PclLocal(double radius_mr, int dims, const float* (*hist)(const Sig&))
      : radius_mr_(radius_mr), dims_(dims), hist_(hist) {}
  Described3D describe(const Cloud& surface, const std::vector<int>& kps, double mr) const override {
    if (!surface.has_normals()) precondition_failed("3D descriptor needs normals");
    auto cloud = to_pcl(surface);
    auto normals = normals_to_pcl(surface);
    pcl::PointCloud<pcl::PointXYZ>::Ptr keypoints(new pcl::PointCloud<pcl::PointXYZ>);
    for (int k : kps) keypoints->push_back((*cloud)[k]);
    Estimator est;
    est.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    est.setRadiusSearch(radius_mr_ * mr);
    est.setSearchSurface(cloud);
    est.setInputNormals(normals);
    est.setInputCloud(keypoints);
    pcl::PointCloud<Sig> out;
    if (!kps.empty()) est.compute(out);
    if (out.size() != kps.size()) {
      Described3D d;
      d.descriptors = cv::Mat::zeros(static_cast<int>(kps.size()), dims_, CV_32F);
      d.valid.assign(kps.size(), 0);
      return d;
    }
    return finish(out, dims_, surface, kps, hist_);
  }

 private:
  double radius_mr_;
  int dims_;
  const float* (*hist_)(const Sig&);
};

const float* fpfh_hist(const pcl::FPFHSignature33& s) { return s.histogram; }
const float* pfh_hist(const pcl::PFHSignature125& s) { return s.histogram; }
const float* shot_hist(const pcl::SHOT352& s) { return s.descriptor; }

class VfhPcl final : public Global3D {
 public:
  std::vector<float> compute(const Cloud& c, double) const override {
    if (!c.has_normals()) precondition_failed("VFH needs normals");
    // Points with non-finite normals are left out of the cloud VFH sees.
    pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::PointCloud<pcl::Normal>::Ptr pn(new pcl::PointCloud<pcl::Normal>);
    for (size_t i = 0; i < c.size(); ++i)
      if (c.normals[i].allFinite()) {
        pc->push_back(pcl::PointXYZ(c.points[i].x(), c.points[i].y(), c.points[i].z()));
        pn->push_back(pcl::Normal(c.normals[i].x(), c.normals[i].y(), c.normals[i].z()));
      }
    if (pc->size() < 3) throw std::runtime_error("VFH: fewer than 3 points with normals");
    pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
    vfh.setInputCloud(pc);
    vfh.setInputNormals(pn);
    vfh.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    pcl::PointCloud<pcl::VFHSignature308> out;
    vfh.compute(out);
    if (out.size() != 1) throw std::runtime_error("VFH produced no descriptor");
    return std::vector<float>(out[0].histogram, out[0].histogram + 308);
  }
};

struct NormalsOptions {
  enum class Neighbourhood { Radius, Knn };
  Neighbourhood neighbourhood = Neighbourhood::Radius;
  double radius = 5.0;
  int k = 20;
};

const ParamBinding<NormalsOptions>& normals_params() {
  using O = NormalsOptions;
  using N = O::Neighbourhood;
  static const auto b =
      ParamBinding<O>()
          .choice("neighbourhood", &O::neighbourhood, EnumTable<N>{{"radius", N::Radius}, {"knn", N::Knn}},
                  "radius search or k nearest neighbours (one of the two)")
          .number("radius", &O::radius, 1.0, 100.0, "search radius in mesh resolutions (neighbourhood radius)")
          .integer("k", &O::k, 3, 500, "neighbours (neighbourhood knn)");
  return b;
}

// The support radius of each local descriptor (its default differs per descriptor).
struct FpfhOptions {
  double radius = 10.0;
};
struct PfhOptions {
  double radius = 8.0;
};
struct ShotOptions {
  double radius = 12.0;
};

template <class O>
const ParamBinding<O>& local_params() {
  static const auto b =
      ParamBinding<O>().number("radius", &O::radius, 1.0, 200.0, "support radius in mesh resolutions");
  return b;
}

}  // namespace

void register_pcl_features(Registry& r) {
  {
    ComponentInfo i;
    i.name = "normals.pcl";
    i.doc =
        "PCA normals over a radius or k nearest neighbours (pcl::NormalEstimation), oriented away from the centroid";
    i.origin = "pcl";
    i.params = normals_params().schema();
    i.check = [](const ParamSet& p, const std::string& path) {
      const bool radius = p.get_string("neighbourhood") == "radius";
      if (radius && p.given("k")) throw InputError(path + ".k", "'k' only applies with neighbourhood \"knn\"");
      if (!radius && p.given("radius"))
        throw InputError(path + ".radius", "'radius' only applies with neighbourhood \"radius\"");
    };
    r.add<Normals3D>(i, [](const ParamSet& p) {
      const NormalsOptions o = normals_params().decode(p);
      return std::make_unique<NormalsPcl>(o.neighbourhood == NormalsOptions::Neighbourhood::Radius, o.radius, o.k);
    });
  }
  auto local = [&](const char* name, const char* doc, const auto& binding, auto make) {
    ComponentInfo i;
    i.name = name;
    i.doc = doc;
    i.origin = "pcl";
    i.params = binding.schema();
    r.add<Descriptor3D>(i, [&binding, make](const ParamSet& p) { return make(binding.decode(p).radius); });
  };
  local("fpfh.pcl", "Fast Point Feature Histogram, 33 bins (pcl::FPFHEstimation)", local_params<FpfhOptions>(),
        [](double rad) {
          return std::make_unique<PclLocal<pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33>,
                                           pcl::FPFHSignature33>>(rad, 33, fpfh_hist);
        });
  local("pfh.pcl", "Point Feature Histogram, 125 bins (pcl::PFHEstimation)", local_params<PfhOptions>(),
        [](double rad) {
          return std::make_unique<PclLocal<pcl::PFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::PFHSignature125>,
                                           pcl::PFHSignature125>>(rad, 125, pfh_hist);
        });
  local("shot.pcl", "Signature of Histograms of OrienTations, 352 bins (pcl::SHOTEstimation)",
        local_params<ShotOptions>(), [](double rad) {
          return std::make_unique<
              PclLocal<pcl::SHOTEstimation<pcl::PointXYZ, pcl::Normal, pcl::SHOT352>, pcl::SHOT352>>(rad, 352,
                                                                                                     shot_hist);
        });
  {
    ComponentInfo i;
    i.name = "vfh.pcl";
    i.doc = "Viewpoint Feature Histogram of a whole cloud, 308 bins (pcl::VFHEstimation)";
    i.origin = "pcl";
    r.add<Global3D>(i, [](const ParamSet&) { return std::make_unique<VfhPcl>(); });
  }
}

}  // namespace fb
