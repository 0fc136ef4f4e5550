// The retrieval2d task: instance-level image retrieval with local features,
// the pipeline of Schmid's instance-level recognition slides (seed 001),
// after Sivic & Zisserman, "Video Google", ICCV 2003 and Philbin et al.,
// "Object retrieval with large vocabularies and fast spatial matching",
// CVPR 2007:
//  - the database: every image of "dataset" (the instances to find) and of
//    the optional "distractors" dataset (never the answer);
//  - the queries: every transformed view of a dataset image under the task's
//    "transforms" (featbench's exact transforms, datasets/transforms2d) and
//    the dataset's real pairs (Graffiti's graf3 of graf1); a query's one
//    relevant database entry is the image it was made from;
//  - detector -> descriptor (every image once) -> index (a classifier of
//    role "retrieval-index": vocabulary-index, descriptor-voting; built once
//    per (detector, descriptor, index) from the database descriptors) ->
//    scores over the database = the ranked list;
//  - spatial verification: the `verify_top` best entries are matched to the
//    query (Lowe ratio test) and fitted by a RANSAC homography
//    (cv::findHomography); they move above the rest, ordered by inlier count
//    (classifiers/visual_words.hpp: homography_inliers, rerank_by_inliers);
//  - per query: tie-aware average precision, precision@k and top-1
//    (harness/metrics/ranking.hpp), before and after verification; a record
//    per (detector+descriptor+index, query group = transform@level or the
//    real pairs) holds their means over the group's queries, the index's size
//    and vocabulary, and the timings (build once; query and verification per
//    query, timed over the repetitions).
#include <algorithm>
#include <limits>
#include <mutex>

#include "classifiers/retrieval_index.hpp"
#include "classifiers/visual_words.hpp"
#include "descriptors/descriptor2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/parallel.hpp"
#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"
#include "harness/metrics/metric_decl.hpp"
#include "harness/metrics/ranking.hpp"
#include "harness/tasks/input_guard.hpp"
#include "harness/tasks/pairs2d.hpp"

namespace fb {
namespace {

struct RetrievalOptions {
  int verify_top = 10;
  int precision_k = 5;
  double ratio = 0.8;
  double ransac_threshold = 3.0;
};

const ParamBinding<RetrievalOptions>& retrieval_params() {
  using O = RetrievalOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("verify_top", &O::verify_top, 0, 100000,
                   "spatial verification: the k best-scored database images re-ranked by RANSAC inliers (0: none)")
          .integer("precision_k", &O::precision_k, 1, 100000, "k of precision_at_k")
          .number("ratio", &O::ratio, 0.05, 1.0, "spatial verification: Lowe ratio test d1/d2 below this")
          .number("ransac_threshold", &O::ransac_threshold, 0.1, 50.0,
                  "spatial verification: cv::findHomography RANSAC reprojection threshold (px)");
  return b;
}

// One image's features as the index and the verification take them.
struct Features {
  cv::Mat rows;  // CV_32F (retrieval_rows)
  std::vector<cv::Point2f> points;
  std::string error;
};

// Per-query results of one (component pair, index).
struct QueryResult {
  double ap = 0, ap_v = 0, pk = 0, pk_v = 0, top1 = 0, top1_v = 0;
  double true_inliers = 0;  // inliers of the relevant image when it was verified, else 0
  std::vector<double> query_wall, query_cpu, verify_wall, verify_cpu;
  ChildTiming query_res, verify_res;  // the calls' page faults and peak-memory growth
  std::string error;
};

// The timing series of a per-query call: sample r = the mean over queries of
// their r-th call (r below the fewest calls any query made).
Samples per_query_series(const std::vector<const std::vector<double>*>& wall,
                         const std::vector<const std::vector<double>*>& cpu,
                         const std::vector<const ChildTiming*>& res) {
  Samples out;
  if (wall.empty()) return out;
  size_t reps = std::numeric_limits<size_t>::max();
  for (const auto* w : wall) reps = std::min(reps, w->size());
  const double n = static_cast<double>(wall.size());
  for (size_t r = 0; r < reps; ++r) {
    Meter::Reading sum;
    for (size_t q = 0; q < wall.size(); ++q)
      sum += {(*wall[q])[r], (*cpu[q])[r], res[q]->minor_faults[r], res[q]->rss_growth_kb[r]};
    out.add({sum.wall_ms / n, sum.cpu_ms / n, sum.minor_faults / n, sum.rss_growth_kb / n});
  }
  return out;
}

class Plan final : public TaskPlan {
 public:
  std::string label;
  PairSource src;
  ComponentRef distractor_ref;
  std::shared_ptr<ImageDataset> distractors;  // null: none
  std::vector<ComponentRef> detectors;
  struct Pair {
    int detector;
    ComponentRef descriptor;
  };
  std::vector<Pair> pairs;
  std::vector<ComponentRef> indexes;
  RetrievalOptions opt;
  const Registry* reg = nullptr;

  // Query groups: the real pairs (when the dataset has them), then each transform@level.
  size_t groups() const {
    size_t g = src.dataset->has_pairs() ? 1 : 0;
    for (const auto& t : src.transforms) g += t.levels.size();
    return g;
  }
  size_t group_of(const ImagePair& p) const {
    const size_t real = src.dataset->has_pairs() ? 1 : 0;
    if (p.transform < 0) return 0;
    size_t g = real;
    for (int t = 0; t < p.transform; ++t) g += src.transforms[t].levels.size();
    const auto& lv = src.transforms[p.transform].levels;
    return g + static_cast<size_t>(std::find(lv.begin(), lv.end(), p.level) - lv.begin());
  }
  std::string group_id(size_t g) const {
    if (src.dataset->has_pairs()) {
      if (g == 0) return "pairs";
      --g;
    }
    for (const auto& t : src.transforms) {
      if (g < t.levels.size()) return t.ref.name + "@" + level_text(t.levels[g]);
      g -= t.levels.size();
    }
    return "";
  }

  // Group g's record "transform": what defines the group's queries (the gate
  // pairs cases by it, not by the display id).
  json group_transform(size_t g) const {
    if (src.dataset->has_pairs()) {
      if (g == 0) return {{"name", "dataset-pairs"}, {"params", json::object()}, {"level", nullptr}};
      --g;
    }
    for (const auto& t : src.transforms) {
      if (g < t.levels.size())
        return {{"name", t.ref.name},
                {"params", t.ref.params.values()},
                {"level", t.levels[g]},
                {"unit", t.level.unit}};
      g -= t.levels.size();
    }
    return json();
  }

  size_t case_count() const override { return pairs.size() * indexes.size() * groups(); }
  void check_data() const override {
    src.dataset->check();
    if (distractors) distractors->check();
  }
  Footprint footprint() const override {
    Footprint f = src.dataset->footprint();
    f.bytes *= (4.0 + static_cast<double>(src.pairs_per_item())) / 3.0;
    if (distractors) f.bytes += distractors->footprint().bytes * 4.0 / 3.0;
    f.cases = static_cast<double>(case_count());
    return f;
  }

  std::vector<json> run(const RunSettings& s, Progress& progress) override {
    const PairSet set = build_pairs(src, s, progress);
    std::vector<cv::Mat> distractor_gray;
    std::vector<std::string> distractor_ids;
    if (distractors)
      for (const ImageItem& it : distractors->load(mix_seed(s.seed, "distractors:" + distractor_ref.key()))) {
        distractor_gray.push_back(to_gray(it.image));
        distractor_ids.push_back(it.id);
      }
    // Images: the database (dataset items, then distractors), then the queries.
    const size_t n_items = set.items.size(), n_db = n_items + distractor_gray.size(), n_q = set.pairs.size();
    const size_t n_img = n_db + n_q;
    auto image = [&](size_t k) -> const cv::Mat& {
      if (k < n_items) return set.gray_a[k];
      if (k < n_db) return distractor_gray[k - n_items];
      return set.pairs[k - n_db].gray_b;
    };
    auto source = [&](size_t k) {
      if (k < n_items) return set.source(k);
      if (k < n_db) {
        InputSource src_k;
        src_k.name = src_k.sequence = distractor_ids[k - n_items];
        return src_k;
      }
      return set.source(n_items + (k - n_db));
    };

    // Detections, once per (detector, image); descriptions once per (pair, image).
    std::vector<std::unique_ptr<Detector2D>> dets(detectors.size());
    std::vector<std::string> det_error(detectors.size());
    for (size_t d = 0; d < detectors.size(); ++d) try {
        dets[d] = reg->create<Detector2D>(detectors[d]);
      } catch (const std::exception& e) {
        det_error[d] = std::string("cannot create detector: ") + e.what();
      }
    std::vector<Detection> det(detectors.size() * n_img);
    progress.add_total(static_cast<long>(det.size()));
    fb::parallel_for(size_t(0), det.size(), [&](size_t k) {
      const size_t d = k / n_img, im = k % n_img;
      if (!dets[d]) det[k].error = det_error[d];
      else if (im >= n_db && !set.pairs[im - n_db].error.empty()) det[k].error = set.pairs[im - n_db].error;
      else det[k] = run_detector(*dets[d], image(im), 1, detectors[d].name, source(im));
      progress.tick();
    });
    std::vector<std::unique_ptr<Descriptor2D>> descs(pairs.size());
    std::vector<std::string> desc_error(pairs.size());
    for (size_t c = 0; c < pairs.size(); ++c) try {
        descs[c] = reg->create<Descriptor2D>(pairs[c].descriptor);
      } catch (const std::exception& e) {
        desc_error[c] = std::string("cannot create descriptor: ") + e.what();
      }
    std::vector<Features> feat(pairs.size() * n_img);
    progress.add_total(static_cast<long>(feat.size()));
    fb::parallel_for(size_t(0), feat.size(), [&](size_t k) {
      const size_t c = k / n_img, im = k % n_img;
      const Detection& dk = det[pairs[c].detector * n_img + im];
      Features& f = feat[k];
      if (!descs[c]) {
        f.error = desc_error[c];
      } else if (!dk.error.empty()) {
        f.error = "detector: " + dk.error;
      } else {
        try {
          const InputGuard guard("descriptor " + pairs[c].descriptor.name, image(im));
          const Described d = descs[c]->compute(image(im), Regions2D{dk.kps, dk.shapes}, source(im));
          guard.check();
          f.rows = retrieval_rows(d.descriptors, descs[c]->distance() == DistanceType::Hamming);
          for (const auto& kp : d.keypoints) f.points.push_back(kp.pt);
        } catch (const std::exception& e) {
          f.error = std::string("descriptor: ") + e.what();
        }
      }
      progress.tick();
    });

    // One index per (pair, index component) over the database images.
    const size_t C = pairs.size(), X = indexes.size();
    std::vector<std::unique_ptr<RetrievalDatabase>> db(C * X);
    std::vector<std::string> db_error(C * X);
    std::vector<Meter::Reading> build_cost(C * X);
    std::vector<size_t> db_descriptors(C, 0);
    for (size_t c = 0; c < C; ++c)
      for (size_t k = 0; k < n_db; ++k) db_descriptors[c] += feat[c * n_img + k].rows.rows;
    progress.add_total(static_cast<long>(C * X));
    fb::parallel_for(size_t(0), C * X, [&](size_t cx) {
      const size_t c = cx / X, x = cx % X;
      std::vector<cv::Mat> rows;
      for (size_t k = 0; k < n_db && db_error[cx].empty(); ++k) {
        const Features& f = feat[c * n_img + k];
        if (!f.error.empty()) db_error[cx] = "database image " + source(k).name + ": " + f.error;
        rows.push_back(f.rows);
      }
      if (db_error[cx].empty()) try {
          const auto index = reg->create<RetrievalIndex>(indexes[x]);
          Meter sw;
          db[cx] = index->build(rows, mix_seed(s.seed, "retrieval-index:" + indexes[x].key()));
          build_cost[cx] = sw.stop();
        } catch (const std::exception& e) {
          db_error[cx] = std::string("cannot build the index: ") + e.what();
        }
      progress.tick();
    });

    // Every query against every index: ranked list, verification, metrics.
    std::vector<QueryResult> qr(C * X * n_q);
    progress.add_total(static_cast<long>(qr.size()));
    fb::parallel_for(size_t(0), qr.size(), [&](size_t k) {
      const size_t cx = k / n_q, q = k % n_q, c = cx / X;
      QueryResult& r = qr[k];
      const Features& fq = feat[c * n_img + n_db + q];
      if (!db[cx]) r.error = db_error[cx];
      else if (!fq.error.empty()) r.error = "query " + set.pairs[q].id + ": " + fq.error;
      else try {
          run_query(r, *db[cx], fq, &feat[c * n_img], n_db, static_cast<size_t>(set.pairs[q].item), s.repetitions);
        } catch (const std::exception& e) {
          r.error = "query " + set.pairs[q].id + ": " + e.what();
        }
      progress.tick();
    });

    const size_t G = groups();
    std::vector<json> records(C * X * G);
    for (size_t cx = 0; cx < C * X; ++cx) {
      const size_t c = cx / X, x = cx % X;
      const ComponentRef& dref = detectors[pairs[c].detector];
      const std::string cl =
          component_label(dref) + "+" + component_label(pairs[c].descriptor) + "+" + component_label(indexes[x]);
      for (size_t g = 0; g < G; ++g) {
        json rec = new_record("retrieval2d", CaseId{label, cl, src.dataset_ref.name, group_id(g)});
        rec["components"] = {{"detector", dref.to_json()},
                             {"descriptor", pairs[c].descriptor.to_json()},
                             {"index", indexes[x].to_json()}};
        // The case is over the whole database: its item is the dataset (as in the case id).
        rec["dataset"] = {{"name", src.dataset_ref.name},
                          {"params", src.dataset_ref.params.values()},
                          {"item", src.dataset_ref.name}};
        rec["transform"] = group_transform(g);
        if (distractors)
          rec["distractors"] = {{"name", distractor_ref.name},
                                {"params", distractor_ref.params.values()},
                                {"images", distractor_gray.size()}};
        std::vector<const QueryResult*> in;
        std::string err;
        for (size_t q = 0; q < n_q; ++q)
          if (group_of(set.pairs[q]) == g) {
            const QueryResult& r = qr[cx * n_q + q];
            if (!r.error.empty() && err.empty()) err = r.error;
            in.push_back(&r);
          }
        if (!err.empty()) {
          fail_record(rec, cl + ": " + err);
        } else {
          evaluate(rec, in, *db[cx], n_items, distractor_gray.size(), db_descriptors[c], build_cost[cx]);
        }
        records[cx * G + g] = std::move(rec);
      }
    }
    keep_selected(s, records, progress);  // run --filter / --shard: the selected cases only
    return records;
  }

  void run_query(QueryResult& r, const RetrievalDatabase& db, const Features& fq, const Features* dbf, size_t n_db,
                 size_t truth, int reps) const {
    const std::vector<double> scores =
        timed_repetitions(reps, r.query_wall, r.query_cpu, &r.query_res, [&] { return db.scores(fq.rows); });
    expects(scores.size() == n_db, "retrieval index: one score per database image");
    const std::vector<int> top = top_k_entries(scores, opt.verify_top);
    const std::vector<int> inliers = timed_repetitions(reps, r.verify_wall, r.verify_cpu, &r.verify_res, [&] {
      std::vector<int> n(top.size());
      for (size_t j = 0; j < top.size(); ++j) {
        const Features& fd = dbf[top[j]];
        n[j] = homography_inliers(fq.points, fq.rows, fd.points, fd.rows, opt.ratio, opt.ransac_threshold);
      }
      return n;
    });
    const std::vector<double> verified = rerank_by_inliers(scores, top, inliers);
    std::vector<char> relevant(n_db, 0);
    relevant[truth] = 1;
    r.ap = tie_aware_average_precision(scores, relevant);
    r.pk = tie_aware_precision_at_k(scores, relevant, opt.precision_k);
    r.top1 = tie_aware_top1(scores, relevant);
    r.ap_v = tie_aware_average_precision(verified, relevant);
    r.pk_v = tie_aware_precision_at_k(verified, relevant, opt.precision_k);
    r.top1_v = tie_aware_top1(verified, relevant);
    for (size_t j = 0; j < top.size(); ++j)
      if (top[j] == static_cast<int>(truth)) r.true_inliers = inliers[j];
  }

  void evaluate(json& rec, const std::vector<const QueryResult*>& in, const RetrievalDatabase& db, size_t n_items,
                size_t n_distractors, size_t n_desc, const Meter::Reading& build_cost) const {
    auto mean = [&](double QueryResult::*f) {
      std::vector<double> v;
      for (const auto* r : in) v.push_back(r->*f);
      return mean_of_defined(v);
    };
    const char* none = "no query in the group";
    set_metric(rec, "queries", static_cast<double>(in.size()), "");
    set_metric(rec, "database_images", static_cast<double>(n_items + n_distractors), "");
    set_metric(rec, "distractor_images", static_cast<double>(n_distractors), "");
    set_metric(rec, "database_descriptors", static_cast<double>(n_desc), "");
    set_metric(rec, "vocabulary_words", db.words(), "");
    set_metric(rec, "index_bytes", static_cast<double>(db.bytes()), "");
    set_metric(rec, "map", mean(&QueryResult::ap), none);
    set_metric(rec, "precision_at_k", mean(&QueryResult::pk), none);
    set_metric(rec, "top1", mean(&QueryResult::top1), none);
    set_metric(rec, "map_verified", mean(&QueryResult::ap_v), none);
    set_metric(rec, "precision_at_k_verified", mean(&QueryResult::pk_v), none);
    set_metric(rec, "top1_verified", mean(&QueryResult::top1_v), none);
    set_metric(rec, "map_gain", mean(&QueryResult::ap_v) - mean(&QueryResult::ap), none);
    set_metric(rec, "true_image_inliers", mean(&QueryResult::true_inliers), none);
    rec["retrieval"] = {{"precision_k", opt.precision_k},
                        {"verify_top", opt.verify_top},
                        {"ratio", opt.ratio},
                        {"ransac_threshold_px", opt.ransac_threshold}};
    std::vector<const std::vector<double>*> qw, qc, vw, vc;
    std::vector<const ChildTiming*> qr, vr;
    for (const auto* r : in) {
      qw.push_back(&r->query_wall);
      qc.push_back(&r->query_cpu);
      qr.push_back(&r->query_res);
      vw.push_back(&r->verify_wall);
      vc.push_back(&r->verify_cpu);
      vr.push_back(&r->verify_res);
    }
    json timing = json::object();
    timing["build"] = timing_json(build_cost);
    timing["build"]["input_size"] = n_desc;
    timing["build"]["input_unit"] = "database descriptors";
    timing["query"] = timing_json(per_query_series(qw, qc, qr));
    timing["query"]["input_size"] = n_items + n_distractors;
    timing["query"]["input_unit"] = "database images";
    timing["verify"] = timing_json(per_query_series(vw, vc, vr));
    timing["verify"]["input_size"] = opt.verify_top;
    timing["verify"]["input_unit"] = "verified images";
    rec["timing"] = timing;
  }
};

class Retrieval2D final : public Task {
 public:
  std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet& o,
                                 const Registry& reg) const override {
    check_task_keys(spec, path, "retrieval2d",
                    {"task", "label", "detectors", "descriptors", "pairs", "indexes", "dataset", "distractors",
                     "transforms", "options"});
    auto plan = std::make_unique<Plan>();
    plan->reg = &reg;
    plan->label = spec.value("label", std::string("retrieval2d"));
    plan->opt = retrieval_params().decode(o);
    DetectorDescriptorPairs dp =
        parse_detector_descriptor_pairs(spec, path, Kind<Detector2D>::name, Kind<Descriptor2D>::name, reg);
    plan->detectors = std::move(dp.detectors);
    for (auto& q : dp.pairs) plan->pairs.push_back({q.detector, std::move(q.descriptor)});
    plan->indexes = parse_component_list(spec, "indexes", Kind<RetrievalIndex>::name, path, reg, true);
    for (size_t i = 0; i < plan->indexes.size(); ++i)
      reg.require<RetrievalIndex>(plan->indexes[i].name, path + ".indexes[" + std::to_string(i) + "]");
    plan->src = parse_pair_source(spec, path, reg);
    if (spec.contains("distractors")) {
      plan->distractor_ref = reg.resolve(spec["distractors"], Kind<ImageDataset>::name, path + ".distractors");
      plan->distractors = reg.create<ImageDataset>(plan->distractor_ref);
    }
    return plan;
  }
};

}  // namespace

void register_retrieval2d(Registry& r) {
  static const metrics::TaskMetrics decls({&metrics::retrieval2d_metrics()});
  ComponentInfo i;
  i.name = "retrieval2d";
  i.doc = "instance retrieval: detector -> descriptor -> index (visual words / voting) -> ranked list, spatial "
          "verification by RANSAC homography; tie-aware mAP, P@k, top-1 before and after";
  i.origin = "native";
  i.params = retrieval_params().schema();
  i.extra["metrics"] = decls.directions();
  i.extra["summary"] = {{"metrics",
                         json::array({json::array({"map", "mAP"}), json::array({"map_verified", "mAP.v"}),
                                      json::array({"top1", "top1"}), json::array({"top1_verified", "top1.v"}),
                                      json::array({"index_bytes", "bytes"})})},
                        {"timing", "query"}};
  i.extra["headline_metrics"] = {"map", "map_verified", "top1_verified"};
  r.add<Task>(i, [](const ParamSet&) { return std::make_unique<Retrieval2D>(); });
}

}  // namespace fb
