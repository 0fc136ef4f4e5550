// Range-scan classification costs (issue 6 targets: k-NN against a
// 600-entry codebook at 100k polygons < 1 s; alpha-expansion on 100k nodes
// with 6 labels < 2 s): scan simulation (CGAL AABB ray casting) plus
// reconstruction, codebook k-NN and CGAL alpha-expansion at 10k, 100k and
// 500k polygons / nodes. Inputs are seeded random (histograms, costs).
// The CGAL Classification peer (cgal.random-forest): features + forest
// (+ graph-cut) on one simulated scan, trained on another.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "classifiers/scan_classifier.hpp"
#include "classifiers/scene_classifier.hpp"
#include "datasets/range_scan.hpp"

namespace {

// n random 125-bin histograms (sparse: 12 filled bins), labels round-robin over 6 classes.
fb::ScanFeatures random_features(int n, fb::ScanPolygons& holder, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::uniform_int_distribution<int> bin(0, 124);
  fb::ScanFeatures f;
  f.lsh = cv::Mat::zeros(n, 125, CV_32F);
  holder.label.resize(n);
  for (int i = 0; i < n; ++i) {
    float* r = f.lsh.ptr<float>(i);
    for (int k = 0; k < 12; ++k) r[bin(g)] += 1.0f / 12;
    holder.label[i] = i % fb::kScanClasses;
  }
  f.valid.assign(n, 1);
  f.polygons = &holder;
  return f;
}

void BM_ScanSimulateReconstruct(benchmark::State& st) {
  fb::SceneSpec spec{4, 2, 5, 8, 6, 30};
  const fb::SceneMesh mesh = fb::make_scene(spec, 3);
  fb::ScannerSpec sp;
  sp.lines = static_cast<int>(st.range(0));
  sp.beams = sp.lines / 5;
  size_t polys = 0;
  for (auto _ : st) {
    const fb::ScanPolygons p = fb::reconstruct(fb::simulate_scan(mesh, sp, 1), 1.5);
    polys = p.size();
    benchmark::DoNotOptimize(polys);
  }
  st.counters["polygons"] = static_cast<double>(polys);
}
BENCHMARK(BM_ScanSimulateReconstruct)->Arg(300)->Arg(900)->Arg(1800)->Unit(benchmark::kMillisecond);

void BM_CodebookKnn(benchmark::State& st) {
  fb::ScanPolygons th, qh;
  std::vector<fb::ScanFeatures> train{random_features(6 * 400, th, 1)};
  const auto& reg = fb::builtin_registry();
  const auto clf = reg.create<fb::PolygonClassifier>(reg.resolve("knn-codebook", "classifier3d", "$"));
  const auto model = clf->train(train, fb::kScanClasses, 1);  // 100 clusters x 6 classes = 600 entries
  const fb::ScanFeatures q = random_features(static_cast<int>(st.range(0)), qh, 2);
  for (auto _ : st) benchmark::DoNotOptimize(model->predict(q));
  st.counters["entries"] = static_cast<double>(model->entries());
  st.SetItemsProcessed(st.iterations() * st.range(0));
}
BENCHMARK(BM_CodebookKnn)->Arg(10000)->Arg(100000)->Arg(500000)->Unit(benchmark::kMillisecond);

// A 4-connected grid of n nodes, 6 labels, random data costs, Potts weight log 15.
void BM_AlphaExpansion(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0)), w = 400, L = fb::kScanClasses;
  std::mt19937_64 g(4);
  std::uniform_real_distribution<double> u(0, 4);
  std::vector<std::vector<double>> cost(L, std::vector<double>(n));
  for (auto& r : cost)
    for (auto& x : r) x = u(g);
  fb::Edges edges;
  for (int i = 0; i < n; ++i) {
    if ((i + 1) % w != 0 && i + 1 < n) edges.emplace_back(i, i + 1);
    if (i + w < n) edges.emplace_back(i, i + w);
  }
  const std::vector<double> wt(edges.size(), std::log(15.0));
  std::vector<std::size_t> init(n);
  for (int i = 0; i < n; ++i) {
    int b = 0;
    for (int l = 1; l < L; ++l)
      if (cost[l][i] < cost[b][i]) b = l;
    init[i] = b;
  }
  for (auto _ : st) {
    std::vector<std::size_t> labels = init;
    benchmark::DoNotOptimize(fb::alpha_expansion(edges, wt, cost, labels));
  }
  st.SetItemsProcessed(st.iterations() * n);
}
BENCHMARK(BM_AlphaExpansion)->Arg(10000)->Arg(100000)->Arg(500000)->Unit(benchmark::kMillisecond)->Iterations(1);

// cgal.random-forest predict (CGAL's features of the test scan, the forest,
// regularization none (0) or graphcut (1)) on a scan of range(0) lines x
// range(0) / 5 beams.
void BM_CgalForestPredict(benchmark::State& st) {
  const fb::SceneSpec spec{4, 2, 5, 8, 6, 30};
  fb::ScannerSpec sp;
  sp.lines = static_cast<int>(st.range(0));
  sp.beams = sp.lines / 5;
  const fb::ScanPolygons train = fb::reconstruct(fb::simulate_scan(fb::make_scene(spec, 3), sp, 1), 1.5);
  const fb::ScanPolygons test = fb::reconstruct(fb::simulate_scan(fb::make_scene(spec, 4), sp, 2), 1.5);
  const auto& reg = fb::builtin_registry();
  const fb::json ref{{"name", "cgal.random-forest"}, {"params", {{"regularization", st.range(1) ? "graphcut" : "none"}}}};
  const auto model = reg.create<fb::SceneClassifier>(reg.resolve(ref, "classifier3d", "$"))->train({&train}, fb::kScanClasses, 1);
  for (auto _ : st) benchmark::DoNotOptimize(model->predict(test));
  st.counters["polygons"] = static_cast<double>(test.size());
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(test.size()));
}
BENCHMARK(BM_CgalForestPredict)->Args({300, 0})->Args({300, 1})->Args({600, 0})->Args({600, 1})->Unit(benchmark::kMillisecond);

}  // namespace
