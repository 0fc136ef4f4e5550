// 3D components at 10k and 100k points (1M as a scaling point, outside the
// ctest smoke run), so the growth of cost per point is visible; and the
// repeatability computation for 100k x 100k keypoints (kd-trees, not all
// pairs). Targets (issue 5): LSH at least as fast per point as PCL's FPFH at
// the same radius; repeatability 100k x 100k under 200 ms.
#include <benchmark/benchmark.h>

#include <random>

#include "harness/app/builtin.hpp"
#include "harness/core/build_options.hpp"
#include "datasets/cloud3d.hpp"
#include "descriptors/descriptor3d.hpp"
#include "harness/tasks/pairs3d.hpp"

using namespace fb;

namespace {

struct Scene {
  Cloud cloud;
  double mr;
  std::vector<int> every;  // every point as a keypoint
};

const Scene& scene(int n) {
  static std::map<int, Scene> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    Scene s;
    s.cloud = synthetic_shape(Shape3D::Scene, n, 99);
    s.mr = mesh_resolution(s.cloud);
    // Descriptors at one point in 50 (keypoint-like density), over the whole surface.
    for (int i = 0; i < n; i += 50) s.every.push_back(i);
    it = cache.emplace(n, std::move(s)).first;
  }
  return it->second;
}

template <class I>
std::unique_ptr<I> make(const std::string& name, const json& params = json::object()) {
  const Registry& r = builtin_registry();
  return r.create<I>(r.resolve(json{{"name", name}, {"params", params}}, Kind<I>::name, "$"));
}

void BM_Normals(benchmark::State& st) {
  const Scene& s = scene(static_cast<int>(st.range(0)));
  const auto n = make<Normals3D>("normals.pcl");
  for (auto _ : st) benchmark::DoNotOptimize(n->estimate(s.cloud, s.mr).data());
  st.counters["points/s"] =
      benchmark::Counter(static_cast<double>(s.cloud.size()) * st.iterations(), benchmark::Counter::kIsRate);
}

void BM_Local(benchmark::State& st, std::string name) {
  const Scene& s = scene(static_cast<int>(st.range(0)));
  // The same support radius for every descriptor: 10 mesh resolutions (LSH: cube of side 2 r).
  const auto d =
      name == "lsh" ? make<Descriptor3D>(name, {{"side", 20.0}}) : make<Descriptor3D>(name, {{"radius", 10.0}});
  for (auto _ : st) benchmark::DoNotOptimize(d->compute(s.cloud, s.every, s.mr).descriptors.data);
  st.counters["keypoints/s"] =
      benchmark::Counter(static_cast<double>(s.every.size()) * st.iterations(), benchmark::Counter::kIsRate);
}

void BM_Keypoints(benchmark::State& st, std::string name) {
  const Scene& s = scene(static_cast<int>(st.range(0)));
  const auto d = make<Keypoint3D>(name);
  size_t n = 0;
  for (auto _ : st) n = d->detect(s.cloud, s.mr).size();
  st.counters["keypoints"] = static_cast<double>(n);
  st.counters["points/s"] =
      benchmark::Counter(static_cast<double>(s.cloud.size()) * st.iterations(), benchmark::Counter::kIsRate);
}

void BM_Repeatability3D(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const Scene& s = scene(n);
  std::vector<Eigen::Vector3f> kps = s.cloud.points;  // every point a keypoint: n x n
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  for (auto _ : st)
    benchmark::DoNotOptimize(repeatability3d(kps, s.cloud.points, kps, T, s.mr, 1.5, {0.5, 1, 1.5, 2, 3, 4}).absolute);
}

// PCL's components only in a build with PCL (FEATBENCH_WITH_PCL=OFF: LSH, on
// the shapes' analytic normals, and the repeatability computation).
const bool registered = [] {
  const bool pcl = FB_BUILT(PCL);
  if (pcl)
    benchmark::RegisterBenchmark("BM_Normals/normals.pcl", BM_Normals)
        ->Arg(10000)
        ->Arg(100000)
        ->Arg(1000000)
        ->Unit(benchmark::kMillisecond);
  for (const char* d : {"fpfh.pcl", "pfh.pcl", "shot.pcl", "lsh"})
    if (pcl || std::string(d) == "lsh")
      benchmark::RegisterBenchmark((std::string("BM_Local/") + d).c_str(), BM_Local, std::string(d))
          ->Arg(10000)
          ->Arg(100000)
          ->Arg(1000000)
          ->Unit(benchmark::kMillisecond);
  for (const char* d : {"sift3d.pcl", "iss3d.pcl", "harris3d.pcl"})
    if (pcl)
      benchmark::RegisterBenchmark((std::string("BM_Keypoints/") + d).c_str(), BM_Keypoints, std::string(d))
          ->Arg(10000)
          ->Arg(100000)
          ->Arg(1000000)
          ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_Repeatability3D", BM_Repeatability3D)
      ->Arg(10000)
      ->Arg(100000)
      ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
