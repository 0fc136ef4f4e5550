// Range-scan classification (MMM seed, issue 6): CGAL ray casting against
// analytic ranges, the scanner and reconstruction, alpha-expansion against a
// brute-force optimum (factor-2 Potts bound), and the classification3d task
// (LSH + kNN codebook alone vs + MRF) on seeded tiny scenes.
#include <gtest/gtest.h>

#include "harness/core/build_options.hpp"
#if FB_BUILT(CGAL)
#include <CGAL/Classification/Evaluation.h>
#endif

#include <cmath>
#include <iostream>
#include <random>

#include "harness/metrics/classification.hpp"
#include "harness/app/builtin.hpp"
#include "classifiers/scan_classifier.hpp"
#include "datasets/range_scan.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "harness/tasks/task.hpp"
#include "test_parts.hpp"

using namespace fb;

namespace {

// One axis-aligned box x in [5, 7], y in [-1, 1], z in [0, 2] (12 triangles).
SceneMesh one_box() {
  SceneMesh m;
  for (int k = 0; k < 8; ++k) m.vertices.emplace_back(k & 1 ? 7.0 : 5.0, k & 2 ? 1.0 : -1.0, k & 4 ? 2.0 : 0.0);
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  m.label.assign(m.triangles.size(), kBuilding);
  m.instance.assign(m.triangles.size(), 1);
  m.instances = 2;
  return m;
}

// A flat ground square z = 0 of half size g.
SceneMesh flat_ground(double g) {
  SceneMesh m;
  m.vertices = {{-g, -g, 0}, {g, -g, 0}, {g, g, 0}, {-g, g, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.label = {kGround, kGround};
  m.instance = {0, 0};
  m.instances = 1;
  return m;
}

}  // namespace

TEST(RangeScan, CgalRayCastingHitsABoxAtTheAnalyticRange) {
  FBTEST_REQUIRE(CGAL);
#if FB_BUILT(CGAL)
  const SceneMesh box = one_box();
  const Eigen::Vector3d o(0, 0, 1);
  const std::vector<Eigen::Vector3d> origins(4, o);
  // Straight at the x = 5 face; up through it at slope 0.1 (hits x = 5 at z = 1.5);
  // away from the box; above it.
  const std::vector<Eigen::Vector3d> dirs{{1, 0, 0}, {1, 0, 0.1}, {-1, 0, 0}, {1, 0, 1}};
  const auto r = cast_rays(box, origins, dirs);
  EXPECT_NEAR(r[0], 5.0, 1e-9);
  EXPECT_NEAR(r[1], 5.0 * std::sqrt(1.01), 1e-9);
  EXPECT_LT(r[2], 0);
  EXPECT_LT(r[3], 0);
#endif
}

TEST(RangeScan, NoiselessScanOfFlatGroundMatchesTheElevationGeometry) {
  FBTEST_REQUIRE(CGAL);
#if FB_BUILT(CGAL)
  ScannerSpec sp;
  sp.lines = 36;
  sp.beams = 10;
  sp.theta_min = -60;
  sp.theta_max = 30;
  sp.height = 1.5;
  sp.noise = 0;
  sp.max_range = 100;
  const RangeScan s = simulate_scan(flat_ground(200), sp, 1);
  int hits = 0;
  for (int l = 0; l < sp.lines; ++l)
    for (int b = 0; b < sp.beams; ++b) {
      const double th = (sp.theta_min + (sp.theta_max - sp.theta_min) * b / (sp.beams - 1)) * M_PI / 180;
      const int i = s.index(l, b);
      if (th < -0.01) {
        const double want = sp.height / std::sin(-th);
        ASSERT_TRUE(s.hit[i]) << l << " " << b;
        EXPECT_NEAR(s.range[i], want, 1e-4 * want);
        EXPECT_NEAR(s.points[i].z(), 0.0, 1e-4);
        EXPECT_EQ(s.label[i], kGround);
        ++hits;
      } else {
        EXPECT_FALSE(s.hit[i] && s.range[i] < 60) << "beam at or above the horizon hit flat ground";
      }
    }
  EXPECT_EQ(hits, 36 * 6);  // beams 0..5 point below the horizon (-60 .. -10 degrees)
#endif
}

TEST(RangeScan, ReconstructionAdjacencyIsSymmetricAndEdgesAreShort) {
  FBTEST_REQUIRE(CGAL);
#if FB_BUILT(CGAL)
  SceneSpec spec;
  spec.extent = 15;
  const SceneMesh mesh = make_scene(spec, 7);
  ScannerSpec sp;
  sp.lines = 120;
  sp.beams = 30;
  const RangeScan s = simulate_scan(mesh, sp, 3);
  const double max_edge = 1.0;
  const ScanPolygons P = reconstruct(s, max_edge);
  ASSERT_GT(P.size(), 2000u);
  size_t with3 = 0;
  for (size_t t = 0; t < P.size(); ++t) {
    EXPECT_LE(P.adjacency[t].size(), 3u);
    with3 += P.adjacency[t].size() == 3;
    for (int u : P.adjacency[t]) {
      EXPECT_NE(static_cast<size_t>(u), t);
      EXPECT_TRUE(std::binary_search(P.adjacency[u].begin(), P.adjacency[u].end(), static_cast<int>(t)));
    }
    for (int e = 0; e < 3; ++e)
      EXPECT_LE((P.points[P.triangles[t][e]] - P.points[P.triangles[t][(e + 1) % 3]]).norm(), max_edge + 1e-5);
    EXPECT_GE(P.label[t], 0);
    EXPECT_LT(P.label[t], kScanClasses);
    EXPECT_GT(P.normal[t].dot(s.origin.cast<float>() - P.centroid[t]), 0.f);
  }
  // Most polygons are interior to a surface patch (three neighbours).
  EXPECT_GT(static_cast<double>(with3) / P.size(), 0.6);
#endif
}

TEST(RangeScan, ScenesAreDeterministicAndHoldEveryClass) {
  FBTEST_REQUIRE(CGAL);
  const auto& reg = builtin_registry();
  const auto d = reg.create<ScanDataset>(
      reg.resolve(json{{"name", "simulated-scans"}, {"params", {{"size", "tiny"}}}}, "scanset3d", "$"));
  const ScanSplit a = d->load(5), b = d->load(5), c = d->load(6);
  ASSERT_EQ(a.train.size(), 2u);
  ASSERT_EQ(a.test.size(), 2u);
  EXPECT_EQ(a.train[0].polygons.points, b.train[0].polygons.points);
  EXPECT_EQ(a.test[1].polygons.label, b.test[1].polygons.label);
  EXPECT_NE(a.train[0].polygons.points, c.train[0].polygons.points);
  EXPECT_NE(a.train[0].seed, a.test[0].seed);
  std::vector<int> count(kScanClasses, 0);
  for (const auto& sc : a.train)
    for (int l : sc.polygons.label) ++count[l];
  for (int k = 0; k < kScanClasses; ++k) EXPECT_GT(count[k], 10) << scan_class_name(k);
  std::cout << "[tiny train polygons]";
  for (int k = 0; k < kScanClasses; ++k) std::cout << " " << scan_class_name(k) << "=" << count[k];
  std::cout << " scene0=" << a.train[0].polygons.size() << "\n";
}

namespace {

// A random Potts problem: n vertices, L labels, each pair joined with
// probability p_edge; costs U(0, 3), weights U(0, 3) * w_scale; labels
// start at the per-vertex argmin.
struct Potts {
  Edges edges;
  std::vector<double> w;
  std::vector<std::vector<double>> cost;
  std::vector<std::size_t> init;
};
Potts random_potts(std::mt19937& rng, size_t n, size_t L, double p_edge, double w_scale) {
  std::uniform_real_distribution<double> U(0, 3), P(0, 1);
  Potts p;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      if (P(rng) < p_edge) p.edges.emplace_back(i, j);
  p.w.resize(p.edges.size());
  for (auto& x : p.w) x = U(rng) * w_scale;
  p.cost.assign(L, std::vector<double>(n));
  for (auto& r : p.cost)
    for (auto& x : r) x = U(rng);
  p.init.resize(n);
  for (size_t i = 0; i < n; ++i) {
    size_t best = 0;
    for (size_t l = 1; l < L; ++l)
      if (p.cost[l][i] < p.cost[best][i]) best = l;
    p.init[i] = best;
  }
  return p;
}

enum class Solver { Bk, Cgal, CgalRounded };
// Runs one solver; the bk solver's per-cycle energies go to `cycles`.
void solve(Solver s, const Potts& p, std::vector<std::size_t>& labels, std::vector<double>* cycles = nullptr) {
  if (s == Solver::Bk) {
    ExpansionStats st = alpha_expansion_bk(p.edges, p.w, p.cost, labels);
    EXPECT_TRUE(st.converged);
    if (cycles) *cycles = st.energies;
  } else {
#if FB_BUILT(CGAL)
    alpha_expansion(p.edges, p.w, p.cost, labels, MaxFlowGraph::AdjacencyList, s == Solver::Cgal ? 0.0 : 1e-6);
#else
    FAIL() << "CGAL's solver in a build without CGAL";
#endif
  }
}

}  // namespace

class AlphaExpansionSolvers : public ::testing::TestWithParam<Solver> {};

// Boykov, Veksler, Zabih (PAMI 2001), theorem 6.1: an expansion-move local
// minimum of a Potts energy is within a factor 2 of the global optimum.
TEST_P(AlphaExpansionSolvers, WithinTheFactorTwoPottsBoundOfTheBruteForceOptimum) {
  if (GetParam() != Solver::Bk) {
    FBTEST_REQUIRE(CGAL);
  }
  std::mt19937 rng(11);
  int strictly_better_than_init = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const size_t n = 7;
    const Potts p = random_potts(rng, n, 3, 0.5, 0.7);
    std::vector<std::size_t> labels = p.init;
    const double e_init = potts_energy(p.edges, p.w, p.cost, labels);
    std::vector<double> cycles;
    solve(GetParam(), p, labels, &cycles);
    const double e = potts_energy(p.edges, p.w, p.cost, labels);
    double opt = 1e300;
    std::vector<std::size_t> x(n, 0);
    for (int code = 0; code < 2187; ++code) {  // 3^7
      int c = code;
      for (size_t i = 0; i < n; ++i, c /= 3) x[i] = c % 3;
      opt = std::min(opt, potts_energy(p.edges, p.w, p.cost, x));
    }
    EXPECT_LE(e, e_init + 1e-12);
    EXPECT_GE(e, opt - 1e-9);
    EXPECT_LE(e, 2 * opt + 1e-9);
    strictly_better_than_init += e < e_init - 1e-9;
    if (GetParam() == Solver::Bk) {
      // Energies per cycle: from the initial labelling, never increasing,
      // ending at the result; the last cycle changed nothing.
      ASSERT_GE(cycles.size(), 2u);
      EXPECT_DOUBLE_EQ(cycles.front(), e_init);
      EXPECT_DOUBLE_EQ(cycles.back(), e);
      for (size_t k = 1; k < cycles.size(); ++k) EXPECT_LE(cycles[k], cycles[k - 1] + 1e-9);
      EXPECT_DOUBLE_EQ(cycles[cycles.size() - 2], cycles.back());
    }
    // Converged: one more run changes nothing (bk: in a single cycle).
    std::vector<std::size_t> again = labels;
    std::vector<double> cycles2;
    solve(GetParam(), p, again, &cycles2);
    EXPECT_EQ(again, labels);
    if (GetParam() == Solver::Bk) EXPECT_EQ(cycles2.size(), 2u);
  }
  EXPECT_GT(strictly_better_than_init, 5);  // the smoothness term matters on these graphs
}
INSTANTIATE_TEST_SUITE_P(
    All, AlphaExpansionSolvers, ::testing::Values(Solver::Bk, Solver::Cgal, Solver::CgalRounded), [](const auto& info) {
      return std::string(info.param == Solver::Bk ? "Bk" : info.param == Solver::Cgal ? "Cgal" : "CgalRounded");
    });

// The native loop and CGAL's run the same moves (labels in order, optimal
// expansion moves); they can part only where a move has several minimum
// cuts. On sparse random graphs their final energies agree closely.
TEST(AlphaExpansion, NativeAndCgalReachTheSameEnergies) {
  FBTEST_REQUIRE(CGAL);
  std::mt19937 rng(3);
  double worst = 0, sum = 0;
  const int trials = 10;
  for (int t = 0; t < trials; ++t) {
    const Potts p = random_potts(rng, 400, 6, 0.012, 0.5);
    std::vector<std::size_t> a = p.init, b = p.init;
    solve(Solver::Bk, p, a);
    solve(Solver::Cgal, p, b);
    const double ea = potts_energy(p.edges, p.w, p.cost, a), eb = potts_energy(p.edges, p.w, p.cost, b);
    const double rel = std::abs(ea - eb) / eb;
    worst = std::max(worst, rel);
    sum += rel;
  }
  std::cout << "[bk vs cgal] relative energy difference: mean " << sum / trials << " worst " << worst << "\n";
  // Measured: identical energies (difference 0) on all ten graphs.
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(sum / trials, 1e-4);
}

TEST(AlphaExpansion, NegativeCostsAreShiftedAndBadInputThrows) {
  std::mt19937 rng(5);
  Potts p = random_potts(rng, 30, 4, 0.2, 0.5);
  std::vector<std::size_t> a = p.init;
  solve(Solver::Bk, p, a);
  Potts q = p;  // a per-vertex constant (here negative) changes nothing
  for (auto& r : q.cost)
    for (size_t i = 0; i < r.size(); ++i) r[i] -= 10.0 + static_cast<double>(i);
  std::vector<std::size_t> b = q.init;
  solve(Solver::Bk, q, b);
  EXPECT_EQ(a, b);
  // CGAL's loop never stops on a negative energy (its stopping test; the
  // stall of issue 6): the wrapper shifts the costs, so this returns, with
  // the native solver's energy. (Without CGAL: the native solver's part only,
  // said on stdout.)
#if FB_BUILT(CGAL)
  std::vector<std::size_t> c = q.init;
  alpha_expansion(q.edges, q.w, q.cost, c);
  EXPECT_LT(potts_energy(q.edges, q.w, q.cost, c), 0.0);
  EXPECT_NEAR(potts_energy(q.edges, q.w, q.cost, c), potts_energy(q.edges, q.w, q.cost, b), 1e-9);
#else
  std::cout << "[not built] CGAL's alpha_expansion on negative costs: needs FEATBENCH_WITH_CGAL=ON\n";
#endif
  // Capacities beyond int (resolution 1e-9: costs up to 3e9) take the long
  // long graph; the result is the same labelling.
  ExpansionOptions fine;
  fine.resolution = 1e-9;
  std::vector<std::size_t> d = p.init;
  alpha_expansion_bk(p.edges, p.w, p.cost, d, fine);
  EXPECT_EQ(d, a);
  auto throws = [](Potts x, std::vector<std::size_t> l) {
    EXPECT_THROW(alpha_expansion_bk(x.edges, x.w, x.cost, l), std::invalid_argument);
  };
  Potts bad = p;
  bad.cost[1][3] = std::nan("");
  throws(bad, p.init);
  bad = p;
  bad.w[0] = -1;
  throws(bad, p.init);
  bad = p;
  bad.edges[0].second = 999;
  throws(bad, p.init);
  std::vector<std::size_t> l = p.init;
  l[0] = 4;
  throws(p, l);
  ExpansionOptions opt;
  opt.resolution = 0;
  EXPECT_THROW(alpha_expansion_bk(p.edges, p.w, p.cost, l = p.init, opt), std::invalid_argument);
}

namespace {

const char* kSuite = R"({"name": "c3d-test", "seed": 1, "repetitions": 1, "tasks": [{"task": "classification3d",
  "dataset": {"name": "simulated-scans", "params": {"size": "tiny"}},
  "smoothers": ["mrf.alpha-expansion"], "objects": "object-features"}]})";

json run_text(const std::string& text, int threads = 0) {
  Suite s = parse_suite(text, "t.json", builtin_registry());
  RunSettings rs;
  rs.seed = 1;
  rs.repetitions = 1;
  rs.threads = threads;
  return run_suite(s, rs, false).report;
}

}  // namespace

TEST(Classification3D, MrfBeatsCodebookKnnAloneOnTinyScenes) {
  FBTEST_REQUIRE(CGAL);
  const json rep = run_text(kSuite);
  const auto& recs = rep["records"];
  ASSERT_EQ(recs.size(), 3u);
  for (const auto& r : recs) {
    ASSERT_EQ(r["status"], "ok") << r.dump();
    // Confusion rows sum to the per-class counts of test polygons.
    const auto& m = r["confusion"]["matrix"];
    double total = 0;
    for (int k = 0; k < kScanClasses; ++k) {
      double row = 0;
      for (int j = 0; j < kScanClasses; ++j) row += m[k][j].get<double>();
      EXPECT_EQ(row, r["metrics"]["polygons." + std::string(scan_class_name(k))].get<double>());
      total += row;
    }
    EXPECT_EQ(total, r["metrics"]["test_polygons"].get<double>());
    // 100 clusters per class, fewer for a class with fewer training polygons.
    EXPECT_LE(r["metrics"]["codebook_entries"].get<double>(), 600.0);
    EXPECT_GE(r["metrics"]["codebook_entries"].get<double>(), 400.0);
  }
  const double oa_knn = recs[0]["metrics"]["overall_accuracy"], oa_mrf = recs[1]["metrics"]["overall_accuracy"];
  const double miou_knn = recs[0]["metrics"]["mean_iou"], miou_mrf = recs[1]["metrics"]["mean_iou"];
  std::cout << "[tiny] OA knn " << oa_knn << " mrf " << oa_mrf << " mmm " << recs[2]["metrics"]["overall_accuracy"]
            << " segments " << recs[2]["metrics"]["test_segments"] << " objects "
            << recs[2]["metrics"]["object_entries"] << "  mIoU knn " << miou_knn << " mrf " << miou_mrf
            << "  test polygons " << recs[0]["metrics"]["test_polygons"] << "  energy "
            << recs[1]["metrics"]["energy_initial"] << " -> " << recs[1]["metrics"]["energy_final"] << "\n";
  for (int k = 0; k < kScanClasses; ++k) {
    const std::string c = scan_class_name(k);
    std::cout << "  " << c << " recall " << recs[0]["metrics"]["recall." + c] << " -> "
              << recs[1]["metrics"]["recall." + c] << " -> " << recs[2]["metrics"]["recall." + c] << "  precision "
              << recs[0]["metrics"]["precision." + c] << " -> " << recs[1]["metrics"]["precision." + c] << " -> "
              << recs[2]["metrics"]["precision." + c] << "\n";
  }
  // Measured at seed 1 (tiny, 2 train + 2 test scenes, 22746 test polygons):
  // OA 0.913 (kNN) -> 0.927 (+MRF) -> 0.946 (MMM); car recall 0.006 -> 0.000
  // -> 0.067 (cars are taken for building walls, the seed's observation; the
  // object features recover a part). Seeds 2-5 order the same way: OA gains
  // of MRF over kNN 0.005-0.015, MMM over MRF 0.018-0.056, MMM car recall
  // 0.11-0.88 where MRF gives 0.00-0.03. Margins below are about 2/3 of seed 1's.
  const double oa_mmm = recs[2]["metrics"]["overall_accuracy"], miou_mmm = recs[2]["metrics"]["mean_iou"];
  EXPECT_GT(oa_knn, 0.88);
  EXPECT_GT(oa_mrf, oa_knn + 0.01);
  EXPECT_GT(miou_mrf, miou_knn + 0.05);
  EXPECT_GT(oa_mmm, oa_mrf + 0.012);
  EXPECT_GT(miou_mmm, miou_mrf + 0.1);
  EXPECT_GT(recs[2]["metrics"]["recall.car"].get<double>(), recs[1]["metrics"]["recall.car"].get<double>() + 0.04);
  EXPECT_LT(recs[2]["metrics"]["energy_final"].get<double>(), recs[2]["metrics"]["energy_initial"].get<double>());
  EXPECT_LT(recs[1]["metrics"]["energy_final"].get<double>(), recs[1]["metrics"]["energy_initial"].get<double>());
  // Per-cycle energies (native solver): one entry per test scene, from the
  // argmax labelling's energy, never increasing, converged.
  for (int v = 1; v <= 2; ++v) {
    const auto& en = recs[v]["energies"];
    ASSERT_EQ(en.size(), 2u);
    double first = 0, last = 0;
    for (const auto& sc : en) {
      EXPECT_TRUE(sc["converged"].get<bool>());
      const auto& c = sc["cycles"];
      ASSERT_GE(c.size(), 2u);
      for (size_t k = 1; k < c.size(); ++k) EXPECT_LE(c[k].get<double>(), c[k - 1].get<double>() + 1e-9);
      first += c.front().get<double>();
      last += c.back().get<double>();
    }
    EXPECT_NEAR(first, recs[v]["metrics"]["energy_initial"].get<double>(), 1e-6);
    EXPECT_NEAR(last, recs[v]["metrics"]["energy_final"].get<double>(), 1e-6);
    EXPECT_EQ(recs[v]["metrics"]["unconverged_scenes"].get<double>(), 0.0);
  }
  // Determinism: the same suite gives the same labels, on one thread too.
  const json rep2 = run_text(kSuite, 1);
  EXPECT_EQ(rep2["records"][1]["confusion"], recs[1]["confusion"]);
  EXPECT_EQ(rep2["records"][0]["confusion"], recs[0]["confusion"]);
  EXPECT_EQ(rep2["records"][2]["confusion"], recs[2]["confusion"]);
}

// featbench's metrics against CGAL's Classification::Evaluation on the same
// labels (random, biased to the truth; class 5 neither true nor predicted, so
// its IoU is undefined and mean IoU must skip it, as CGAL's does). CGAL's
// confusion(a, b) counts items of result a and truth b (its arguments are
// swapped relative to their names: DESIGN.md).
// A selection (run --filter / --shard) runs the shared stages only for the
// variants it selects (objects only for the object variant); each selected
// variant keeps the full run's values.
TEST(Classification3D, SelectedVariantsKeepTheFullRunsValues) {
  FBTEST_REQUIRE(CGAL);
  const json full = run_text(kSuite);
  ASSERT_EQ(full["records"].size(), 3u);
  for (const size_t pick : {0, 2}) {  // k-NN alone; k-NN + objects + MRF
    const json& want = full["records"][pick];
    Suite s = parse_suite(kSuite, "t.json", builtin_registry());
    RunSettings rs;
    rs.seed = 1;
    rs.repetitions = 1;
    rs.select = [&](size_t, const json& r) { return r["case_id"] == want["case_id"]; };
    const json one = run_suite(s, rs, false).report;
    ASSERT_EQ(one["records"].size(), 1u) << want["case_id"];
    EXPECT_EQ(one["records"][0]["status"], "ok") << one["records"][0]["error"];
    EXPECT_EQ(one["records"][0]["metrics"], want["metrics"]) << want["case_id"];
  }
}

TEST(Classification3D, MetricsAgreeWithCgalEvaluation) {
  FBTEST_REQUIRE(CGAL);
#if FB_BUILT(CGAL)
  std::mt19937 rng(9);
  std::vector<int> truth(5000), result(5000);
  for (size_t i = 0; i < truth.size(); ++i) {
    truth[i] = static_cast<int>(rng() % 5);
    result[i] = rng() % 3 ? truth[i] : static_cast<int>(rng() % 5);
  }
  CGAL::Classification::Label_set labels;
  for (int k = 0; k < kScanClasses; ++k) labels.add(scan_class_name(k));
  CGAL::Classification::Evaluation ev(labels, truth, result);  // confusion() is not const in CGAL 5.5
  std::vector<std::vector<double>> conf(kScanClasses, std::vector<double>(kScanClasses, 0));
  for (size_t i = 0; i < truth.size(); ++i) conf[truth[i]][result[i]] += 1;
  json rec = json::object();
  classification_metrics(rec, conf);
  const json& m = rec["metrics"];
  EXPECT_NEAR(m["overall_accuracy"].get<double>(), ev.accuracy(), 1e-6);
  EXPECT_NEAR(m["mean_iou"].get<double>(), ev.mean_intersection_over_union(), 1e-6);
  for (int k = 0; k < 5; ++k) {
    const std::string c = scan_class_name(k);
    EXPECT_NEAR(m["precision." + c].get<double>(), ev.precision(labels[k]), 1e-6) << c;
    EXPECT_NEAR(m["recall." + c].get<double>(), ev.recall(labels[k]), 1e-6) << c;
    EXPECT_NEAR(m["iou." + c].get<double>(), ev.intersection_over_union(labels[k]), 1e-6) << c;
    for (int j = 0; j < 5; ++j)
      EXPECT_EQ(rec["confusion"]["matrix"][k][j].get<double>(),
                static_cast<double>(ev.confusion(labels[j], labels[k])));
  }
  EXPECT_TRUE(m["iou.person"].is_null());
  // The pure function the record is written from (harness/metrics/classification.hpp).
  const metrics::ClassScores s = metrics::classification_scores(conf);
  EXPECT_NEAR(s.overall_accuracy, ev.accuracy(), 1e-6);
  EXPECT_NEAR(s.mean_iou, ev.mean_intersection_over_union(), 1e-6);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(s.iou[k], ev.intersection_over_union(labels[k]), 1e-6);
  EXPECT_TRUE(std::isnan(s.precision[5]) && std::isnan(s.recall[5]) && std::isnan(s.iou[5]));
  EXPECT_EQ(s.support[5], 0.0);
#endif
}

// F1 and mean F1 against CGAL's Evaluation::f1_score / mean_f1_score, with
// a third of the truth unlabelled (-1: CGAL's Evaluation skips such items,
// as classification3d's scoring does) and class 3 true but never predicted
// (F1 0 in both), class 4 neither (F1 undefined: CGAL's NaN, featbench's
// null, left out of both means).
TEST(Classification3D, F1AgreesWithCgalEvaluationWithUnlabelledItems) {
  FBTEST_REQUIRE(CGAL);
#if FB_BUILT(CGAL)
  std::mt19937 rng(17);
  const int L = 5;
  std::vector<int> truth(4000), result(4000);
  std::vector<std::vector<double>> conf(L, std::vector<double>(L, 0));
  for (size_t i = 0; i < truth.size(); ++i) {
    truth[i] = rng() % 3 == 0 ? -1 : static_cast<int>(rng() % 4);
    result[i] = rng() % 2 ? std::max(truth[i], 0) : static_cast<int>(rng() % 3);
    if (result[i] == 3) result[i] = 2;
    if (truth[i] >= 0) conf[truth[i]][result[i]] += 1;
  }
  CGAL::Classification::Label_set labels;
  const std::vector<std::string> names = {"ground", "vegetation", "roof", "car", "fence"};
  for (const auto& n : names) labels.add(n.c_str());
  CGAL::Classification::Evaluation ev(labels, truth, result);
  json rec = json::object();
  classification_metrics(rec, conf, names);
  const json& m = rec["metrics"];
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(m["f1." + names[k]].get<double>(), ev.f1_score(labels[k]), 1e-6) << names[k];
    EXPECT_NEAR(m["recall." + names[k]].get<double>(), ev.recall(labels[k]), 1e-6) << names[k];
  }
  EXPECT_EQ(m["f1.car"].get<double>(), 0.0);
  EXPECT_TRUE(m["f1.fence"].is_null());
  EXPECT_TRUE(std::isnan(ev.f1_score(labels[4])));
  EXPECT_NEAR(m["mean_f1"].get<double>(), ev.mean_f1_score(), 1e-6);
  EXPECT_NEAR(m["overall_accuracy"].get<double>(), ev.accuracy(), 1e-6);
  EXPECT_NEAR(m["mean_iou"].get<double>(), ev.mean_intersection_over_union(), 1e-6);
  EXPECT_EQ(static_cast<double>(ev.number_of_items()),
            m["polygons.ground"].get<double>() + m["polygons.vegetation"].get<double>() +
                m["polygons.roof"].get<double>() + m["polygons.car"].get<double>());
#endif
}

TEST(Classification3D, BadInputNamesItsPath) {
  FBTEST_REQUIRE(CGAL);
  auto err = [](const std::string& text) {
    try {
      parse_suite(text, "s.json", builtin_registry());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head = R"({"name": "x", "tasks": [{"task": "classification3d", "dataset": "simulated-scans", )";
  EXPECT_NE(err(head + R"("objects": "object-features"}]})").find("$.tasks[0].objects"), std::string::npos);
  EXPECT_NE(err(head + R"("classifier": "mrf.alpha-expansion"}]})").find("$.tasks[0].classifier"), std::string::npos);
  EXPECT_NE(err(head + R"("smoothers": ["knn-codebook"]}]})").find("$.tasks[0].smoothers[0]"), std::string::npos);
  EXPECT_NE(err(head + R"("smoothers": [{"name": "mrf.alpha-expansion", "params": {"phi_l": 0.05}}]}]})").find("phi_l"),
            std::string::npos);
}
