// Range-scan classification costs (issue 6 targets: k-NN against a
// 600-entry codebook at 100k polygons < 1 s; alpha-expansion on 100k nodes
// with 6 labels < 2 s): scan simulation (CGAL AABB ray casting) plus
// reconstruction, codebook k-NN and alpha-expansion (native over libmaxflow
// and CGAL's, side by side) at 10k, 100k and 500k polygons / nodes. Inputs are seeded random (histograms, costs).
// The CGAL Classification peer (cgal.random-forest): features + forest
// (+ graph-cut) on one simulated scan, trained on another.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <random>

#include "harness/app/builtin.hpp"
#include "harness/core/build_options.hpp"
#include "classifiers/scan_classifier.hpp"
#include "classifiers/scene_classifier.hpp"
#include "datasets/range_scan.hpp"
#include "descriptors/descriptor3d.hpp"
#include "harness/core/registry.hpp"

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

#if FB_BUILT(CGAL)  // scan simulation (CGAL ray casting) and what runs on simulated scans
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

// The task's default descriptor: LSH with the paper's 0.8 m cube.
std::unique_ptr<fb::Descriptor3D> lsh_08() {
  const auto& reg = fb::builtin_registry();
  return reg.create<fb::Descriptor3D>(
      reg.resolve(fb::json{{"name", "lsh"}, {"params", {{"side", 0.8}, {"side_unit", "absolute"}}}}, "descriptor3d",
                  "$"));
}

// LSH (0.8 m cube, the paper's) of every polygon of the scans above (the
// classification3d task's description stage), on all threads.
void BM_LshScan(benchmark::State& st) {
  fb::SceneSpec spec{4, 2, 5, 8, 6, 30};
  const fb::SceneMesh mesh = fb::make_scene(spec, 3);
  fb::ScannerSpec sp;
  sp.lines = static_cast<int>(st.range(0));
  sp.beams = sp.lines / 5;
  const fb::ScanPolygons p = fb::reconstruct(fb::simulate_scan(mesh, sp, 1), 1.5);
  const auto desc = lsh_08();
  for (auto _ : st) benchmark::DoNotOptimize(fb::describe_polygons(*desc, p).lsh.data);
  st.counters["polygons"] = static_cast<double>(p.size());
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(p.size()));
}
BENCHMARK(BM_LshScan)->Arg(300)->Arg(900)->Arg(1800)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif  // FB_BUILT(CGAL)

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

// A 4-connected grid of n nodes, 6 labels, random data costs U(0, 4), Potts
// weight log 15 (the paper's phi_L / phi_S): harder than a scene's costs,
// whose argmax is mostly right. Solvers side by side on the same problem:
// 0 = native expansion over libmaxflow (the default), 1 = CGAL with Boost's
// adjacency_list, 2 = CGAL with Boost's compressed_sparse_row.
struct GridPotts {
  fb::Edges edges;
  std::vector<double> w;
  std::vector<std::vector<double>> cost;
  std::vector<std::size_t> init;
};
GridPotts grid_potts(int n) {
  const int width = 400, L = fb::kScanClasses;
  GridPotts p;
  std::mt19937_64 g(4);
  std::uniform_real_distribution<double> u(0, 4);
  p.cost.assign(L, std::vector<double>(n));
  for (auto& r : p.cost)
    for (auto& x : r) x = u(g);
  for (int i = 0; i < n; ++i) {
    if ((i + 1) % width != 0 && i + 1 < n) p.edges.emplace_back(i, i + 1);
    if (i + width < n) p.edges.emplace_back(i, i + width);
  }
  p.w.assign(p.edges.size(), std::log(15.0));
  p.init.resize(n);
  for (int i = 0; i < n; ++i) {
    int b = 0;
    for (int l = 1; l < L; ++l)
      if (p.cost[l][i] < p.cost[b][i]) b = l;
    p.init[i] = b;
  }
  return p;
}

void BM_AlphaExpansion(benchmark::State& st) {
  const int solver = static_cast<int>(st.range(0)), n = static_cast<int>(st.range(1));
  const GridPotts p = grid_potts(n);
  double energy = 0, cycles = 0;
  for (auto _ : st) {
    std::vector<std::size_t> labels = p.init;
    if (solver == 0) {
      const fb::ExpansionStats s = fb::alpha_expansion_bk(p.edges, p.w, p.cost, labels);
      cycles = s.cycles;
    } else {
#if FB_BUILT(CGAL)
      fb::alpha_expansion(p.edges, p.w, p.cost, labels,
                          solver == 1 ? fb::MaxFlowGraph::AdjacencyList : fb::MaxFlowGraph::CompressedSparseRow);
#endif
    }
    energy = fb::potts_energy(p.edges, p.w, p.cost, labels);
    benchmark::DoNotOptimize(energy);
  }
  st.counters["energy"] = energy;
  st.counters["energy_initial"] = fb::potts_energy(p.edges, p.w, p.cost, p.init);
  if (solver == 0) st.counters["cycles"] = cycles;
  st.SetItemsProcessed(st.iterations() * n);
}
// CGAL's solvers (1, 2) only in a build with CGAL.
void alpha_expansion_args(benchmark::internal::Benchmark* b) {
  for (int n : {10000, 100000, 500000}) b->Args({0, n});
  if (FB_BUILT(CGAL)) {
    for (int n : {10000, 100000, 500000}) b->Args({1, n});
    for (int n : {10000, 100000}) b->Args({2, n});
  }
}
BENCHMARK(BM_AlphaExpansion)
    ->ArgNames({"solver", "nodes"})
    ->Apply(alpha_expansion_args)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

#if FB_BUILT(CGAL)  // on simulated scans

// The MRF of a real pipeline: a simulated-scans test scene (tiny ~11k,
// medium ~145k polygons), LSH (0.8 m) and a knn-codebook trained on one
// training scene give P^s; the smoother (mrf.alpha-expansion, the paper's
// parameters) runs on the scene's polygon adjacency. Arg 0: solver (0 bk,
// 1 cgal), arg 1: 0 tiny, 1 medium. The setup (scan, LSH, codebook) is not timed.
struct SceneMrf {
  fb::ScanSplit split;
  cv::Mat ps;
};
const SceneMrf& scene_mrf(int size) {
  static std::map<int, SceneMrf> cache;
  auto it = cache.find(size);
  if (it != cache.end()) return it->second;
  const auto& reg = fb::builtin_registry();
  const auto ds = reg.create<fb::ScanDataset>(
      reg.resolve(fb::json{{"name", "simulated-scans"},
                           {"params", {{"size", size ? "medium" : "tiny"}, {"train_scenes", 1}, {"test_scenes", 1}}}},
                  "scanset3d", "$"));
  SceneMrf m;
  m.split = ds->load(7);
  const auto desc = lsh_08();
  const std::vector<fb::ScanFeatures> train{fb::describe_polygons(*desc, m.split.train[0].polygons)};
  const auto model = reg.create<fb::PolygonClassifier>(reg.resolve("knn-codebook", "classifier3d", "$"))
                         ->train(train, fb::kScanClasses, 1);
  m.ps = model->predict(fb::describe_polygons(*desc, m.split.test[0].polygons));
  return cache.emplace(size, std::move(m)).first->second;
}

void BM_MrfScene(benchmark::State& st) {
  const SceneMrf& m = scene_mrf(static_cast<int>(st.range(1)));
  const auto& reg = fb::builtin_registry();
  const auto sm = reg.create<fb::LabelSmoother>(
      reg.resolve(fb::json{{"name", "mrf.alpha-expansion"}, {"params", {{"solver", st.range(0) == 0 ? "bk" : "cgal"}}}},
                  "classifier3d", "$"));
  const fb::ScanPolygons& g = m.split.test[0].polygons;
  fb::SmoothResult r;
  for (auto _ : st) {
    r = sm->smooth(g, m.ps, nullptr);
    benchmark::DoNotOptimize(r.labels.data());
  }
  st.counters["polygons"] = static_cast<double>(g.size());
  st.counters["edges"] = static_cast<double>(g.edge_count());
  st.counters["energy"] = r.energy_final;
  st.counters["energy_initial"] = r.energy_initial;
  if (!r.cycle_energies.empty()) st.counters["cycles"] = static_cast<double>(r.cycle_energies.size() - 1);
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(g.size()));
}
BENCHMARK(BM_MrfScene)
    ->ArgNames({"solver", "medium"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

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
  const fb::json ref{{"name", "cgal.random-forest"},
                     {"params", {{"regularization", st.range(1) ? "graphcut" : "none"}}}};
  const auto model =
      reg.create<fb::SceneClassifier>(reg.resolve(ref, "classifier3d", "$"))->train({&train}, fb::kScanClasses, 1);
  for (auto _ : st) benchmark::DoNotOptimize(model->predict(test));
  st.counters["polygons"] = static_cast<double>(test.size());
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(test.size()));
}
BENCHMARK(BM_CgalForestPredict)
    ->Args({300, 0})
    ->Args({300, 1})
    ->Args({600, 0})
    ->Args({600, 1})
    ->Unit(benchmark::kMillisecond);
#endif  // FB_BUILT(CGAL)

}  // namespace
