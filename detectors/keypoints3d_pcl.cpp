// PCL's 3D keypoint detectors, mapped back to input points.
//   sift3d.pcl   pcl::SIFTKeypoint on PointNormal, whose "intensity" is the
//                curvature (rotation invariant; on PointXYZ it would be z, which
//                is not). Its keypoints are points of its downsampled octave
//                clouds, not input points (getKeypointsIndices is empty in PCL
//                1.13), so each is mapped to its nearest input point.
//   iss3d.pcl    Y. Zhong, "Intrinsic shape signatures", ICCV Workshops 2009 (pcl::ISSKeypoint3D)
//   harris3d.pcl pcl::HarrisKeypoint3D (Harris on normals), Sipiran & Bustos 2011 style
// Scales and radii are in mesh resolutions. Output indices are sorted and unique.
#include <pcl/features/normal_3d.h>
#include <pcl/keypoints/harris_3d.h>
#include <pcl/keypoints/iss_3d.h>
#include <pcl/keypoints/sift_keypoint.h>
#include <pcl/console/print.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>

#include "detectors/detector3d.hpp"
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

template <class P>
std::vector<int> to_indices(const pcl::PointCloud<P>& kps, const KdTree3& tree) {
  std::vector<int> out;
  for (const auto& k : kps) {
    if (!std::isfinite(k.x) || !std::isfinite(k.y) || !std::isfinite(k.z)) continue;
    const auto nn = tree.knn(Eigen::Vector3f(k.x, k.y, k.z), 1);
    if (!nn.empty()) out.push_back(nn[0].first);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(const Cloud& c) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : c.points) out->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return out;
}

class Sift3D final : public Keypoint3D {
 public:
  Sift3D(double min_scale, int octaves, int scales, double contrast, double curvature_radius)
      : min_scale_(min_scale), octaves_(octaves), scales_(scales), contrast_(contrast), curv_radius_(curvature_radius) {
  }
  std::vector<int> find(const Cloud& c, double mr) const override {
    auto pc = xyz(c);
    // Curvature: PCA over a radius (the input normals carry no curvature).
    pcl::NormalEstimation<pcl::PointXYZ, pcl::PointNormal> ne;
    ne.setInputCloud(pc);
    ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    ne.setRadiusSearch(curv_radius_ * mr);
    pcl::PointCloud<pcl::PointNormal>::Ptr pn(new pcl::PointCloud<pcl::PointNormal>);
    ne.compute(*pn);
    for (size_t i = 0; i < pn->size(); ++i) {
      (*pn)[i].x = (*pc)[i].x;
      (*pn)[i].y = (*pc)[i].y;
      (*pn)[i].z = (*pc)[i].z;
      if (!std::isfinite((*pn)[i].curvature)) (*pn)[i].curvature = 0;
    }
    pcl::SIFTKeypoint<pcl::PointNormal, pcl::PointWithScale> sift;
    sift.setSearchMethod(pcl::search::KdTree<pcl::PointNormal>::Ptr(new pcl::search::KdTree<pcl::PointNormal>));
    sift.setScales(static_cast<float>(min_scale_ * mr), octaves_, scales_);
    sift.setMinimumContrast(static_cast<float>(contrast_));
    sift.setInputCloud(pn);
    pcl::PointCloud<pcl::PointWithScale> kps;
    sift.compute(kps);
    KdTree3 tree(c.points);
    return to_indices(kps, tree);
  }

 private:
  double min_scale_;
  int octaves_, scales_;
  double contrast_, curv_radius_;
};

class Iss3D final : public Keypoint3D {
 public:
  Iss3D(double salient, double nonmax, double t21, double t32, int min_nb)
      : salient_(salient), nonmax_(nonmax), t21_(t21), t32_(t32), min_nb_(min_nb) {}
  std::vector<int> find(const Cloud& c, double mr) const override {
    auto pc = xyz(c);
    pcl::ISSKeypoint3D<pcl::PointXYZ, pcl::PointXYZ> iss;
    iss.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    iss.setSalientRadius(salient_ * mr);
    iss.setNonMaxRadius(nonmax_ * mr);
    iss.setThreshold21(t21_);
    iss.setThreshold32(t32_);
    iss.setMinNeighbors(min_nb_);
    iss.setNumberOfThreads(1);
    iss.setInputCloud(pc);
    pcl::PointCloud<pcl::PointXYZ> kps;
    iss.compute(kps);
    KdTree3 tree(c.points);
    return to_indices(kps, tree);
  }

 private:
  double salient_, nonmax_, t21_, t32_;
  int min_nb_;
};

class Harris3D final : public Keypoint3D {
 public:
  Harris3D(double radius, double threshold) : radius_(radius), threshold_(threshold) {}
  std::vector<int> find(const Cloud& c, double mr) const override {
    auto pc = xyz(c);
    pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
    for (const auto& n : c.normals) normals->push_back(pcl::Normal(n.x(), n.y(), n.z()));
    pcl::HarrisKeypoint3D<pcl::PointXYZ, pcl::PointXYZI, pcl::Normal> h;
    h.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    h.setRadius(static_cast<float>(radius_ * mr));
    h.setNonMaxSupression(true);
    h.setRefine(false);
    h.setThreshold(static_cast<float>(threshold_));
    h.setNormals(normals);
    h.setNumberOfThreads(1);
    h.setInputCloud(pc);
    pcl::PointCloud<pcl::PointXYZI> kps;
    h.compute(kps);
    KdTree3 tree(c.points);
    return to_indices(kps, tree);
  }

 private:
  double radius_, threshold_;
};

struct Sift3DOptions {
  double min_scale = 2.0;
  int octaves = 4;
  int scales_per_octave = 4;
  double min_contrast = 0.001;
  double curvature_radius = 4.0;
};

const ParamBinding<Sift3DOptions>& sift3d_params() {
  using O = Sift3DOptions;
  static const auto b = ParamBinding<O>()
                            .number("min_scale", &O::min_scale, 0.5, 100.0, "smallest scale (mesh resolutions)")
                            .integer("octaves", &O::octaves, 1, 10, "number of octaves")
                            .integer("scales_per_octave", &O::scales_per_octave, 1, 10, "scales per octave")
                            .number("min_contrast", &O::min_contrast, 0.0, 1.0, "minimum |DoG| of curvature")
                            .number("curvature_radius", &O::curvature_radius, 1.0, 50.0,
                                    "radius of the curvature estimate (mesh resolutions)");
  return b;
}

struct Iss3DOptions {
  double salient_radius = 6.0;
  double non_max_radius = 4.0;
  double threshold21 = 0.975;
  double threshold32 = 0.975;
  int min_neighbors = 5;
};

const ParamBinding<Iss3DOptions>& iss3d_params() {
  using O = Iss3DOptions;
  static const auto b =
      ParamBinding<O>()
          .number("salient_radius", &O::salient_radius, 1.0, 100.0, "scatter-matrix radius (mesh resolutions)")
          .number("non_max_radius", &O::non_max_radius, 1.0, 100.0, "non-maximum suppression radius (mesh resolutions)")
          .number("threshold21", &O::threshold21, 0.1, 1.0, "maximum ratio lambda2 / lambda1")
          .number("threshold32", &O::threshold32, 0.1, 1.0, "maximum ratio lambda3 / lambda2")
          .integer("min_neighbors", &O::min_neighbors, 1, 1000, "minimum neighbours within the salient radius");
  return b;
}

struct Harris3DOptions {
  double radius = 6.0;
  double threshold = 1e-4;
};

const ParamBinding<Harris3DOptions>& harris3d_params() {
  using O = Harris3DOptions;
  static const auto b = ParamBinding<O>()
                            .number("radius", &O::radius, 1.0, 100.0, "neighbourhood radius (mesh resolutions)")
                            .number("threshold", &O::threshold, 0.0, 1.0, "minimum Harris response");
  return b;
}

}  // namespace

void register_pcl_keypoints(Registry& r) {
  {
    ComponentInfo i;
    i.name = "sift3d.pcl";
    i.doc = "3D SIFT on curvature (pcl::SIFTKeypoint<PointNormal>), mapped to nearest input points";
    i.origin = "pcl";
    i.params = sift3d_params().schema();
    r.add<Keypoint3D>(i, [](const ParamSet& p) {
      const Sift3DOptions o = sift3d_params().decode(p);
      return std::make_unique<Sift3D>(o.min_scale, o.octaves, o.scales_per_octave, o.min_contrast, o.curvature_radius);
    });
  }
  {
    ComponentInfo i;
    i.name = "iss3d.pcl";
    i.doc = "Intrinsic Shape Signatures keypoints (pcl::ISSKeypoint3D)";
    i.origin = "pcl";
    i.params = iss3d_params().schema();
    r.add<Keypoint3D>(i, [](const ParamSet& p) {
      const Iss3DOptions o = iss3d_params().decode(p);
      return std::make_unique<Iss3D>(o.salient_radius, o.non_max_radius, o.threshold21, o.threshold32, o.min_neighbors);
    });
  }
  {
    ComponentInfo i;
    i.name = "harris3d.pcl";
    i.doc = "3D Harris on normals (pcl::HarrisKeypoint3D), non-maximum suppressed";
    i.origin = "pcl";
    i.params = harris3d_params().schema();
    r.add<Keypoint3D>(i, [](const ParamSet& p) {
      const Harris3DOptions o = harris3d_params().decode(p);
      return std::make_unique<Harris3D>(o.radius, o.threshold);
    });
  }
}

}  // namespace fb
