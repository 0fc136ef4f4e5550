// cgal.random-forest (classifiers/cgal_classification.cpp): CGAL's
// Classification package as a scene-classifier peer in classification3d.
// Trained on one tiny simulated scene, tested on two others; measured values
// with their margins, determinism over thread counts and seeds, and the task's
// "peers" records.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <iostream>

#include "harness/app/builtin.hpp"
#include "classifiers/scene_classifier.hpp"
#include "datasets/range_scan.hpp"
#include "harness/app/runner.hpp"
#include "harness/app/suite.hpp"
#include "test_parts.hpp"
#include "test_registry.hpp"

using namespace fb;

namespace {

const ScanSplit& tiny_split() {
  static const ScanSplit split = [] {
    const auto& reg = builtin_registry();
    const auto d = reg.create<ScanDataset>(
        reg.resolve(json{{"name", "simulated-scans"},
                         {"params", {{"size", "tiny"}, {"train_scenes", 1}, {"test_scenes", 2}}}},
                    "scanset3d", "$"));
    return d->load(1);
  }();
  return split;
}

std::unique_ptr<SceneClassifier> make(const json& params) {
  const auto& reg = builtin_registry();
  return reg.create<SceneClassifier>(
      reg.resolve(json{{"name", "cgal.random-forest"}, {"params", params}}, "classifier3d", "$"));
}

// Labels of every test scene.
std::vector<std::vector<int>> run(const SceneClassifier& c, std::uint64_t seed, size_t* features = nullptr) {
  const ScanSplit& s = tiny_split();
  std::vector<const ScanPolygons*> train;
  for (const auto& sc : s.train) train.push_back(&sc.polygons);
  const auto model = c.train(train, kScanClasses, seed);
  if (features) *features = model->features();
  std::vector<std::vector<int>> out;
  for (const auto& sc : s.test) out.push_back(model->predict(sc.polygons));
  return out;
}

double accuracy(const std::vector<std::vector<int>>& labels) {
  const ScanSplit& s = tiny_split();
  double hit = 0, n = 0;
  for (size_t k = 0; k < s.test.size(); ++k)
    for (size_t i = 0; i < labels[k].size(); ++i) {
      hit += labels[k][i] == s.test[k].polygons.label[i];
      n += 1;
    }
  return hit / n;
}

double recall(const std::vector<std::vector<int>>& labels, int cls) {
  const ScanSplit& s = tiny_split();
  double hit = 0, n = 0;
  for (size_t k = 0; k < s.test.size(); ++k)
    for (size_t i = 0; i < labels[k].size(); ++i)
      if (s.test[k].polygons.label[i] == cls) {
        hit += labels[k][i] == cls;
        n += 1;
      }
  return n > 0 ? hit / n : 0;
}

}  // namespace

TEST(CgalRandomForest, BeatsTheMajorityClassOnTinyScenes) {
  FBTEST_REQUIRE(CGAL);
  const ScanSplit& s = tiny_split();
  size_t features = 0;
  const auto labels = run(*make(json::object()), 3, &features);
  ASSERT_EQ(labels.size(), s.test.size());
  std::vector<double> count(kScanClasses, 0);
  double n = 0;
  for (size_t k = 0; k < s.test.size(); ++k) {
    ASSERT_EQ(labels[k].size(), s.test[k].polygons.size());
    for (int l : labels[k]) {
      ASSERT_GE(l, 0);
      ASSERT_LT(l, kScanClasses);
    }
    for (int l : s.test[k].polygons.label) count[l] += 1;
    n += static_cast<double>(s.test[k].polygons.size());
  }
  const double majority = *std::max_element(count.begin(), count.end()) / n;
  const double oa = accuracy(labels), car = recall(labels, kCar);
  std::cout << "[tiny 1+2] cgal.random-forest OA " << oa << " majority " << majority << " car recall " << car
            << " features " << features << "\n";
  // 10 features a scale x 5 scales + the normals' verticality.
  EXPECT_EQ(features, 51u);
  // Measured (model seed 3, tiny scenes of dataset seed 1, 1 train + 2 test,
  // 2 threads): OA 0.827 against a majority (ground) rate of 0.562, car
  // recall 0.774. Most of the errors are ground taken for step (flat
  // horizontal patches; one training scene). The OA varies much with the
  // scenes: 0.65-0.96 over three suite seeds in classification3d (README), so
  // the margins are wide.
  EXPECT_GT(oa, majority + 0.1);
  EXPECT_GT(car, 0.2);
}

TEST(CgalRandomForest, RegularizationsOnTinyScenes) {
  FBTEST_REQUIRE(CGAL);
  const auto none = run(*make(json::object()), 3);
  const auto gc = run(*make({{"regularization", "graphcut"}}), 3);
  const auto ls = run(*make({{"regularization", "local-smoothing"}}), 3);
  const double oa = accuracy(none), oa_gc = accuracy(gc), oa_ls = accuracy(ls);
  std::cout << "[tiny 1+2] OA none " << oa << " graphcut " << oa_gc << " local-smoothing " << oa_ls << "\n";
  // Measured: OA 0.827 (none), 0.836 (graphcut, strength 0.2, one cut),
  // 0.827 (local smoothing, 12 neighbours). Neither raises the OA reliably:
  // in classification3d at suite seeds 1-3 graphcut moved it by +0.014,
  // -0.009, +0.074 and local smoothing by +0.081, -0.002, +0.047. What holds
  // is that they change labels and do not lower the OA by more than 0.02.
  EXPECT_NE(gc, none);
  EXPECT_NE(ls, none);
  EXPECT_GT(oa_gc, oa - 0.02);
  EXPECT_GT(oa_ls, oa - 0.02);
}

TEST(CgalRandomForest, SameLabelsOnOneAndTwoThreadsAndForTheSameSeed) {
  FBTEST_REQUIRE(CGAL);
  const auto c = make({{"regularization", "graphcut"}, {"trees", 10}});
  std::vector<std::vector<int>> one, two, again, other;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    one = run(*c, 5);
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    two = run(*c, 5);
    again = run(*c, 5);
    other = run(*c, 6);
  }
  EXPECT_EQ(one, two);
  EXPECT_EQ(two, again);
  EXPECT_NE(two, other);  // the seed permutes the training rows, so the forest's bags
}

TEST(CgalRandomForest, ParametersAreChecked) {
  FBTEST_REQUIRE(CGAL);
  const auto& reg = builtin_registry();
  auto err = [&](const json& params) {
    try {
      reg.resolve(json{{"name", "cgal.random-forest"}, {"params", params}}, "classifier3d", "$.p");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err({{"strength", 1.0}}).find("strength"), std::string::npos);
  EXPECT_NE(err({{"regularization", "local-smoothing"}, {"subdivisions", 4}}).find("subdivisions"), std::string::npos);
  EXPECT_NE(err({{"neighbors", 8}}).find("neighbors"), std::string::npos);
  EXPECT_EQ(err({{"regularization", "graphcut"}, {"strength", 1.0}, {"subdivisions", 4}, {"neighbors", 8}}), "");
  EXPECT_NE(err({{"regularization", "mrf"}}).find("regularization"), std::string::npos);
}

namespace {

// A peer that always throws: its record fails, the others stand.
class Throwing final : public SceneClassifier {
 public:
  std::unique_ptr<SceneModel> train(const std::vector<const ScanPolygons*>&, int, std::uint64_t) const override {
    throw std::runtime_error("no model today");
  }
};

}  // namespace

TEST(Classification3D, PeersGetRecordsOfTheirOwn) {
  FBTEST_REQUIRE(CGAL);
  const Registry reg = fbtest::builtin_plus<SceneClassifier, Throwing>("throwing", "test peer that throws",
                                                                       json{{"role", kRoleSceneClassifier}});
  const char* text = R"({"name": "peers", "seed": 1, "repetitions": 1, "tasks": [{"task": "classification3d",
    "dataset": {"name": "simulated-scans", "params": {"size": "tiny", "train_scenes": 1, "test_scenes": 1}},
    "peers": [{"name": "cgal.random-forest", "params": {"trees": 10}}, "throwing"]}]})";
  Suite s = parse_suite(text, "t.json", reg);
  RunSettings rs;
  rs.repetitions = 1;
  const json rep = run_suite(s, rs, false).report;
  const auto& recs = rep["records"];
  ASSERT_EQ(recs.size(), 3u);
  EXPECT_EQ(recs[0]["status"], "ok");  // lsh + knn-codebook
  const json& peer = recs[1];
  ASSERT_EQ(peer["status"], "ok") << peer.dump();
  EXPECT_EQ(peer["variant"], "cgal.random-forest[trees=10]");
  EXPECT_EQ(peer["components"]["classifier"]["name"], "cgal.random-forest");
  EXPECT_EQ(peer["metrics"]["features"], 51.0);
  EXPECT_EQ(peer["metrics"]["test_polygons"], recs[0]["metrics"]["test_polygons"]);
  double total = 0;
  for (const auto& row : peer["confusion"]["matrix"])
    for (const auto& v : row) total += v.get<double>();
  EXPECT_EQ(total, peer["metrics"]["test_polygons"].get<double>());
  for (const char* t : {"train", "predict", "inference", "scenes"}) EXPECT_TRUE(peer["timing"].contains(t)) << t;
  EXPECT_EQ(recs[2]["status"], "failed");
  EXPECT_EQ(recs[2]["variant"], "throwing");
  EXPECT_NE(recs[2].dump().find("no model today"), std::string::npos);
}

TEST(Classification3D, PeersMustBeSceneClassifiers) {
  FBTEST_REQUIRE(CGAL);
  const std::string head = R"({"name": "x", "tasks": [{"task": "classification3d", "dataset": "simulated-scans", )";
  try {
    parse_suite(head + R"("peers": ["knn-codebook"]}]})", "s.json", builtin_registry());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("$.tasks[0].peers[0]"), std::string::npos) << e.what();
  }
}
