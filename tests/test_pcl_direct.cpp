// featbench's PFH, FPFH and VFH against direct PCL calls on the same inputs:
// bit-identical outputs (the wrappers add validity marking, nothing else).
// In a build without PCL the same tests are skipped, with the reason.
#include <gtest/gtest.h>

#include "test_parts.hpp"

#if FB_BUILT(PCL)
#include <pcl/features/fpfh.h>
#include <pcl/features/pfh.h>
#include <pcl/features/vfh.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cstring>

#include "harness/app/builtin.hpp"
#include "datasets/cloud3d.hpp"
#include "descriptors/descriptor3d.hpp"

using namespace fb;

namespace {

struct Inputs {
  Cloud cloud;
  double mr = 0;
  std::vector<int> kps;
  pcl::PointCloud<pcl::PointXYZ>::Ptr pc{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::Normal>::Ptr pn{new pcl::PointCloud<pcl::Normal>};
  pcl::PointCloud<pcl::PointXYZ>::Ptr pk{new pcl::PointCloud<pcl::PointXYZ>};
};

Inputs inputs() {
  Inputs in;
  in.cloud = synthetic_shape(Shape3D::Scene, 4000, 11);  // analytic normals: no estimation involved
  in.mr = mesh_resolution(in.cloud);
  for (int i = 0; i < static_cast<int>(in.cloud.size()); i += 53) in.kps.push_back(i);
  for (size_t i = 0; i < in.cloud.size(); ++i) {
    in.pc->push_back(pcl::PointXYZ(in.cloud.points[i].x(), in.cloud.points[i].y(), in.cloud.points[i].z()));
    in.pn->push_back(pcl::Normal(in.cloud.normals[i].x(), in.cloud.normals[i].y(), in.cloud.normals[i].z()));
  }
  for (int k : in.kps) in.pk->push_back((*in.pc)[k]);
  return in;
}

template <class I>
std::unique_ptr<I> make(const std::string& name, double radius) {
  const Registry& r = builtin_registry();
  return r.create<I>(r.resolve(json{{"name", name}, {"params", {{"radius", radius}}}}, Kind<I>::name, "$"));
}

template <class Est, class Sig>
void expect_identical(const std::string& name, int dims, const float* (*hist)(const Sig&)) {
  const Inputs in = inputs();
  const double radius_mr = 8.0;
  const Described3D ours = make<Descriptor3D>(name, radius_mr)->compute(in.cloud, in.kps, in.mr);
  Est est;
  est.setSearchMethod(typename pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  est.setRadiusSearch(radius_mr * in.mr);
  est.setSearchSurface(in.pc);
  est.setInputNormals(in.pn);
  est.setInputCloud(in.pk);
  pcl::PointCloud<Sig> ref;
  est.compute(ref);
  ASSERT_EQ(ref.size(), in.kps.size());
  ASSERT_EQ(ours.descriptors.rows, static_cast<int>(in.kps.size()));
  int valid = 0;
  for (size_t k = 0; k < in.kps.size(); ++k) {
    if (!ours.valid[k]) continue;
    ++valid;
    EXPECT_EQ(std::memcmp(ours.descriptors.ptr<float>(static_cast<int>(k)), hist(ref[k]), sizeof(float) * dims), 0)
        << name << " keypoint " << k;
  }
  EXPECT_GT(valid, static_cast<int>(in.kps.size()) * 9 / 10);
}

const float* fpfh_h(const pcl::FPFHSignature33& s) { return s.histogram; }
const float* pfh_h(const pcl::PFHSignature125& s) { return s.histogram; }

TEST(PclDirect, FpfhIsBitIdentical) {
  expect_identical<pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33>,
                   pcl::FPFHSignature33>("fpfh.pcl", 33, fpfh_h);
}

TEST(PclDirect, PfhIsBitIdentical) {
  expect_identical<pcl::PFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::PFHSignature125>,
                   pcl::PFHSignature125>("pfh.pcl", 125, pfh_h);
}

TEST(PclDirect, VfhIsBitIdentical) {
  const Inputs in = inputs();
  const Registry& r = builtin_registry();
  const auto ours = r.create<Global3D>(r.resolve("vfh.pcl", "global3d", "$"))->compute(in.cloud, in.mr);
  pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
  vfh.setInputCloud(in.pc);
  vfh.setInputNormals(in.pn);
  vfh.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  pcl::PointCloud<pcl::VFHSignature308> ref;
  vfh.compute(ref);
  ASSERT_EQ(ref.size(), 1u);
  ASSERT_EQ(ours.size(), 308u);
  EXPECT_EQ(std::memcmp(ours.data(), ref[0].histogram, sizeof(float) * 308), 0);
}

TEST(PclDirect, InvalidNormalsAreMarkedAndExcluded) {
  Inputs in = inputs();
  in.cloud.normals[in.kps[3]] = Eigen::Vector3f::Constant(std::nanf(""));
  const Described3D d = make<Descriptor3D>("fpfh.pcl", 8.0)->compute(in.cloud, in.kps, in.mr);
  EXPECT_EQ(d.valid[3], 0);
  EXPECT_EQ(d.valid[4], 1);
}

}  // namespace

#else  // FB_BUILT(PCL)

namespace {

TEST(PclDirect, FpfhIsBitIdentical) { FBTEST_REQUIRE(PCL); }
TEST(PclDirect, PfhIsBitIdentical) { FBTEST_REQUIRE(PCL); }
TEST(PclDirect, VfhIsBitIdentical) { FBTEST_REQUIRE(PCL); }
TEST(PclDirect, InvalidNormalsAreMarkedAndExcluded) { FBTEST_REQUIRE(PCL); }

}  // namespace

#endif  // FB_BUILT(PCL)
