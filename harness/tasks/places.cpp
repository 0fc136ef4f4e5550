// The places task: vision-based topological localisation as the seed (P.
// Robertson, "Introduction to SLAM, Part II") reports it after J. Kosecka et
// al., "Qualitative image based localization in indoor environments", CVPR
// 2003, where single-view SIFT voting recognised 82 % of the frames and HMM
// filtering over the place graph 96 %.
// For every (recognizer, filter) and every test route of a place dataset:
//  - the recognizer builds its database from the exploration route (once per
//    recognizer, timed once) and scores every frame of the training and test
//    routes (C(i) per place, timed over the repetitions);
//  - single-view label = argmax_i C(i); forward label = argmax of the filtered
//    posterior P(L_t | o_1..t); Viterbi label = the most likely route;
//  - per-frame recognition rate (accuracy) of each, their gains, the rates on
//    the hard frames (boundary, degraded or occluded), the share of each
//    method's errors that falls on boundary frames (transitions between
//    places), confusion matrices [truth][label];
//  - the retrieval metrics of visual place recognition (issue 13): Recall@N
//    (N = 1, 5, 10) of the single-view place ranking C(i), a place being a
//    positive when it lies within `positive_hops` hops of the true place on
//    the place graph (the route distance of a topological map; 0: the true
//    place only), and the loop-closure precision-recall curve of the
//    single-view decisions (argmax place, confidence C(best) / sum C) with
//    its recall at 100% precision (harness/metrics/places.hpp).
// The filter is fitted once per (recognizer, filter) from the training
// routes' scores (Baum-Welch when the filter asks for it).
// Unexplored places (issue 13, FAB-MAP's "new place"): the options
// `withhold` (a fraction of the places, drawn from the run's seed) or
// `withhold_places` (a list of names) leave places out of the map: the
// exploration route's frames of them are dropped, the database and the
// filter's graph (the subgraph of the mapped places) hold the rest, and the
// test routes, unchanged random walks over the whole world, leave the mapped
// part and come back. A frame of a withheld place has truth "new". The
// accuracy, hard-frame, boundary-share and Recall@N metrics and the confusion
// rows of places are then over the mapped frames only; loop closure counts
// new frames as queries without a true match; the new_place_* metrics score
// the filter's "new" decisions (a filter without the new-place state never
// decides new). The same metrics come with a filter that has the state
// (hmm new_place true) even when nothing is withheld (false-new rate).
#include <tbb/parallel_for.h>

#include <limits>
#include <mutex>
#include <queue>
#include <random>
#include <set>

#include "harness/metrics/metric_decl.hpp"
#include "harness/metrics/new_place.hpp"
#include "harness/metrics/places.hpp"
#include "classifiers/place_recognition.hpp"
#include "harness/core/parallel.hpp"
#include "datasets/places.hpp"
#include "harness/tasks/input_guard.hpp"
#include "harness/tasks/pairs2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"

namespace fb {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A list of classifiers that must all build interface I.
template <class I>
std::vector<ComponentRef> parse_classifier_list(const json& spec, const std::string& key, const std::string& path,
                                                const Registry& reg) {
  auto refs = parse_component_list(spec, key, Kind<I>::name, path, reg, true);
  for (size_t i = 0; i < refs.size(); ++i)
    reg.require<I>(refs[i].name, path + "." + key + "[" + std::to_string(i) + "]");
  return refs;
}

json confusion_json(const PlaceGraph& g, const std::vector<int>& truth, const std::vector<int>& label) {
  return {{"classes", g.names}, {"matrix", place_confusion(g.size(), truth, label)}};
}

struct PlacesOptions {
  int positive_hops = 0;
  double withhold = 0;
  std::string withhold_places;
};
const ParamBinding<PlacesOptions>& places_params() {
  using O = PlacesOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("positive_hops", &O::positive_hops, 0, 100,
                   "Recall@N and loop closure: a place within this many graph hops of the true place is a positive")
          .number("withhold", &O::withhold, 0.0, 0.9,
                  "share of the places left out of the map (drawn from the seed; at least one when > 0): their "
                  "frames are new places")
          .text("withhold_places", &O::withhold_places,
                "comma-separated place names left out of the map (instead of withhold), e.g. \"p2,p5\"");
  return b;
}

// Hops from place `from` to every place of g (breadth first; -1: unreachable).
std::vector<int> hops_from(const PlaceGraph& g, int from) {
  std::vector<int> d(g.size(), -1);
  std::queue<int> q;
  d[from] = 0;
  q.push(from);
  while (!q.empty()) {
    const int u = q.front();
    q.pop();
    for (int v : g.neighbours[u])
      if (d[v] < 0) {
        d[v] = d[u] + 1;
        q.push(v);
      }
  }
  return d;
}

// The map the recognizer and the filter see: the world without its withheld places.
struct MappedWorld {
  PlaceGraph map;                     // the mapped places (induced subgraph), renumbered 0..m-1
  PlaceRoute exploration;             // the exploration route's frames of mapped places, renumbered
  std::vector<int> world;             // mapped index -> world place
  std::vector<int> index;             // world place -> mapped index; -1: withheld
  std::vector<std::string> withheld;  // names, in world order
  bool any_withheld() const { return !withheld.empty(); }
};

MappedWorld map_world(const PlaceWorld& w, const std::vector<char>& out) {
  MappedWorld mw;
  const int n = w.graph.size();
  mw.index.assign(n, -1);
  for (int p = 0; p < n; ++p) {
    if (out[p]) {
      mw.withheld.push_back(w.graph.names[p]);
    } else {
      mw.index[p] = static_cast<int>(mw.world.size());
      mw.world.push_back(p);
      mw.map.names.push_back(w.graph.names[p]);
    }
  }
  mw.map.neighbours.resize(mw.world.size());
  for (size_t i = 0; i < mw.world.size(); ++i)
    for (int q : w.graph.neighbours[mw.world[i]])
      if (mw.index[q] >= 0) mw.map.neighbours[i].push_back(mw.index[q]);
  mw.exploration.id = w.exploration.id;
  for (const auto& f : w.exploration.frames)
    if (mw.index[f.place] >= 0) {
      mw.exploration.frames.push_back(f);
      mw.exploration.frames.back().place = mw.index[f.place];
    }
  return mw;
}

// The elements of v where mask is set.
template <class T>
std::vector<T> masked(const std::vector<T>& v, const std::vector<char>& mask) {
  std::vector<T> out;
  for (size_t k = 0; k < v.size(); ++k)
    if (mask[k]) out.push_back(v[k]);
  return out;
}

struct Scored {
  std::vector<double> c;
  std::vector<double> wall, cpu;
  ChildTiming res;              // the calls' page faults and peak-memory growth
  std::vector<double> outside;  // C of the world's outside places (database: map + outside places)
};

class Plan final : public TaskPlan {
 public:
  std::string label;
  ComponentRef dataset_ref;
  std::shared_ptr<PlaceDataset> dataset;
  std::vector<ComponentRef> recognizers, filters;
  std::vector<int> sampled;  // per filter: outside places its model reads (SequenceFilter::sampled_places)
  int positive_hops = 0;
  double withhold = 0;
  std::vector<std::string> withhold_names;
  std::string task_path, options_path;  // "$.tasks[i]", "$.tasks[i].options": for errors found once loaded
  const Registry* reg = nullptr;

  // Which world places are left out of the map (withhold: a seeded draw of
  // round(withhold x n) places, at least 1 and at most n - 1).
  std::vector<char> withheld_places(const PlaceGraph& g, std::uint64_t seed) const {
    const int n = g.size();
    std::vector<char> out = named_places(g.names);
    if (withhold_names.empty() && withhold > 0) {
      const int k = std::clamp(static_cast<int>(std::lround(withhold * n)), 1, n - 1);
      std::vector<int> order(n);
      for (int p = 0; p < n; ++p) order[p] = p;
      std::mt19937_64 g64(seed);
      for (int i = n - 1; i > 0; --i) std::swap(order[i], order[g64() % (i + 1)]);  // Fisher-Yates
      for (int i = 0; i < k; ++i) out[order[i]] = 1;
    }
    if (std::count(out.begin(), out.end(), 1) >= n)
      throw InputError(options_path + ".withhold_places", "every place withheld: the map would be empty");
    return out;
  }
  // withhold_places as a mask over `names` (the world's places); throws
  // InputError naming the option for a name that is not a place, or when
  // every place is named. Checked at parse when the dataset knows its names
  // before load (PlaceDataset::place_names), else once the world is built.
  std::vector<char> named_places(const std::vector<std::string>& names) const {
    std::vector<char> out(names.size(), 0);
    for (const auto& name : withhold_names) {
      const auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end())
        throw InputError(options_path + ".withhold_places",
                         "no place \"" + name + "\" in the dataset (its places: " +
                             (names.empty() ? std::string("none") : names.front() + " .. " + names.back()) + ")");
      out[it - names.begin()] = 1;
    }
    if (!names.empty() && std::count(out.begin(), out.end(), 1) >= static_cast<long>(names.size()))
      throw InputError(options_path + ".withhold_places", "every place withheld: the map would be empty");
    return out;
  }

  // The dataset's key (ComponentRef::key) without `outside_places`: the training places outside the map
  // come from their own seed stream, so asking for them leaves the world, its routes and the withheld draw
  // as they are (the same seeds as before the option existed).
  std::string world_key() const {
    json v = dataset_ref.params.values();
    if (v.is_object()) v.erase("outside_places");
    return dataset_ref.name + v.dump();
  }

  size_t case_count() const override { return recognizers.size() * filters.size() * dataset->test_routes(); }
  void check_data() const override { dataset->check(); }
  Footprint footprint() const override {
    Footprint f = dataset->footprint();
    f.cases = static_cast<double>(case_count());
    return f;
  }

  std::vector<json> run(const RunSettings& s, Progress& progress) override {
    const PlaceWorld w = dataset->load(mix_seed(s.seed, "dataset:" + world_key()));
    const MappedWorld mw = map_world(w, withheld_places(w.graph, mix_seed(s.seed, "withhold:" + world_key())));
    const int n = mw.map.size();
    // Every frame to score: training routes, then test routes.
    std::vector<const PlaceRoute*> routes;
    for (const auto& r : w.training) routes.push_back(&r);
    for (const auto& r : w.test) routes.push_back(&r);
    std::vector<std::pair<size_t, size_t>> frames;  // (route, frame)
    for (size_t r = 0; r < routes.size(); ++r)
      for (size_t k = 0; k < routes[r]->frames.size(); ++k) frames.emplace_back(r, k);

    const size_t R = recognizers.size();
    // FAB-MAP's sampled new place: when a filter reads outside places, a second
    // database of the mapped places (0..n-1) and the world's outside places
    // (n..n+S-1), built by the same recognizer, scores every frame too.
    const int S = w.outside_places;
    const bool need_outside = S > 0 && std::any_of(sampled.begin(), sampled.end(), [](int k) { return k > 0; });
    PlaceRoute with_outside = mw.exploration;
    if (need_outside)
      for (const auto& f : w.outside.frames) {
        with_outside.frames.push_back(f);
        with_outside.frames.back().place = n + f.place;
      }
    const size_t F = filters.size(), T = w.test.size();
    auto skeleton = [&](size_t k) {
      const size_t r = k / (F * T), f = (k / T) % F;
      json rec = new_record("places", CaseId{label, component_label(recognizers[r]) + "+" + component_label(filters[f]),
                                             w.test[k % T].id, ""});
      rec["components"] = {{"classifier", recognizers[r].to_json()}, {"filter", filters[f].to_json()}};
      return rec;
    };
    // A selection (run --filter / --shard / --resume): only the recognizers
    // and filters of selected cases build, score and fit (a recognizer scores
    // every frame: the filters are fitted on the training routes).
    std::vector<char> selected(R * F * T, 1), rf_needed(R * F, 1), r_needed(R, 1), outside_needed(R, 1);
    if (s.select) {
      std::fill(rf_needed.begin(), rf_needed.end(), 0);
      std::fill(r_needed.begin(), r_needed.end(), 0);
      std::fill(outside_needed.begin(), outside_needed.end(), 0);
      for (size_t k = 0; k < selected.size(); ++k) {
        if (!(selected[k] = s.runs(k, skeleton(k)))) continue;
        const size_t r = k / (F * T), f = (k / T) % F;
        rf_needed[r * F + f] = r_needed[r] = 1;
        if (sampled[f] > 0) outside_needed[r] = 1;
      }
    }
    std::vector<std::unique_ptr<PlaceIndex>> index(R), outside_index(R);
    std::vector<std::string> error(R);
    std::vector<Meter::Reading> build_cost(R);
    fb::parallel_for(size_t(0), R, [&](size_t r) {
      if (!r_needed[r]) return;
      try {
        const auto rec = reg->create<PlaceRecognizer>(recognizers[r]);
        Meter sw;
        index[r] = rec->build(mw.exploration, n);
        build_cost[r] = sw.stop();
        if (need_outside && outside_needed[r]) outside_index[r] = rec->build(with_outside, n + S);  // untimed
      } catch (const std::exception& e) {
        error[r] = std::string("cannot build the place database: ") + e.what();
      }
    });
    std::vector<Scored> scored(R * frames.size());
    progress.add_total(static_cast<long>(scored.size()));
    fb::parallel_for(size_t(0), scored.size(), [&](size_t q) {
      const size_t r = q / frames.size();
      const auto [ri, k] = frames[q % frames.size()];
      if (index[r]) {
        try {
          const cv::Mat& gray = routes[ri]->frames[k].gray;  // (a structured binding cannot be captured in C++17)
          const InputGuard guard("place recognizer " + recognizers[r].name, gray);
          scored[q].c = timed_repetitions(s.repetitions, scored[q].wall, scored[q].cpu, &scored[q].res,
                                          [&] { return index[r]->scores(gray); });
          if (outside_index[r]) {
            const std::vector<double> all = outside_index[r]->scores(gray);  // untimed (the vote timing is the map's)
            scored[q].outside.assign(all.begin() + std::min<size_t>(n, all.size()), all.end());
          }
          guard.check();
        } catch (const std::exception& e) {
          static std::mutex mu;
          std::lock_guard<std::mutex> lock(mu);
          if (error[r].empty()) error[r] = std::string("scoring a view failed: ") + e.what();
        }
      }
      progress.tick();
    });

    std::vector<json> records(R * F * T);
    fb::parallel_for(size_t(0), R * F, [&](size_t rf) {
      if (!rf_needed[rf]) return;
      const size_t r = rf / F, f = rf % F;
      // Scores per route; the model's rows: the mapped places', then the first K outside places' when it reads them.
      const int K = sampled[f];
      std::vector<PlaceScores> route_scores(routes.size()), model_scores(routes.size());
      for (size_t q = 0; q < frames.size(); ++q) {
        const Scored& sc = scored[r * frames.size() + q];
        route_scores[frames[q].first].push_back(sc.c);
        std::vector<double> row = sc.c;
        if (K > 0 && static_cast<int>(sc.outside.size()) >= K)
          row.insert(row.end(), sc.outside.begin(), sc.outside.begin() + K);
        model_scores[frames[q].first].push_back(std::move(row));
      }
      std::string err = error[r];
      if (err.empty() && K > S)
        err = task_path + ".filters[" + std::to_string(f) + "]: reads " + std::to_string(K) +
              " sampled places outside the map; the dataset gives " + std::to_string(S) +
              " (its option outside_places)";
      std::unique_ptr<SequenceModel> model;
      if (err.empty()) {
        try {
          const auto filt = reg->create<SequenceFilter>(filters[f]);
          const std::vector<PlaceScores> training(model_scores.begin(), model_scores.begin() + w.training.size());
          model = filt->fit(mw.map, training);
        } catch (const std::exception& e) {
          err = std::string("cannot fit the filter: ") + e.what();
        }
      }
      for (size_t t = 0; t < T; ++t) {
        if (!selected[rf * T + t]) continue;
        const PlaceRoute& route = w.test[t];
        json rec = skeleton(rf * T + t);
        rec["dataset"] = {{"name", dataset_ref.name}, {"params", dataset_ref.params.values()}, {"item", route.id}};
        if (!err.empty()) {
          fail_record(rec, err);
        } else {
          try {
            evaluate(rec, w, mw, route, route_scores[w.training.size() + t], model_scores[w.training.size() + t], K,
                     *model, *index[r], &scored[r * frames.size()], frames, w.training.size() + t, build_cost[r],
                     s.repetitions);
          } catch (const std::exception& e) {
            fail_record(rec, std::string("evaluation failed: ") + e.what());
          }
        }
        records[rf * T + t] = std::move(rec);
      }
    });
    // A selection keeps only its records (README: Partial runs).
    keep_selected(s, records, progress);
    return records;
  }

  // sc: the mapped places' scores (single view, retrieval); msc: the model's rows (sc, then K outside places' C).
  void evaluate(json& rec, const PlaceWorld& w, const MappedWorld& mw, const PlaceRoute& route, const PlaceScores& sc,
                const PlaceScores& msc, int K, const SequenceModel& model, const PlaceIndex& index,
                const Scored* scored, const std::vector<std::pair<size_t, size_t>>& frames, size_t route_index,
                const Meter::Reading& build_cost, int reps) const {
    const size_t n_frames = route.frames.size();
    // truth: the mapped place; -1: a withheld place (new).
    std::vector<int> truth, single;
    std::vector<char> mapped(n_frames);
    for (size_t k = 0; k < n_frames; ++k) {
      truth.push_back(mw.index[route.frames[k].place]);
      single.push_back(argmax(sc[k]));
      mapped[k] = truth.back() >= 0;
    }
    std::vector<int> fwd, vit;
    // Per frame: a whole route's filter (smoothing) divided by its frames.
    const double per = 1.0 / static_cast<double>(std::max<size_t>(1, n_frames));
    auto per_frame = [per](Meter::Reading r) {
      r.wall_ms *= per;
      r.cpu_ms *= per;
      r.minor_faults *= per;
      r.rss_growth_kb *= per;
      return r;
    };
    Samples filter_steps, viterbi_steps;
    for (int rep = 0; rep < reps; ++rep) {
      Meter a;
      auto x = model.filter(msc);
      filter_steps.add(per_frame(a.stop()));
      Meter b;
      auto y = model.smooth(msc);
      viterbi_steps.add(per_frame(b.stop()));
      if (rep == 0) {
        fwd = std::move(x);
        vit = std::move(y);
      }
    }
    // Vote time per frame, per repetition: the mean over the route's frames,
    // over the repetitions every frame has (the series policy may stop a
    // frame's series early).
    size_t vote_reps = static_cast<size_t>(std::max(0, reps));
    for (size_t q = 0; q < frames.size(); ++q)
      if (frames[q].first == route_index) vote_reps = std::min(vote_reps, scored[q].wall.size());
    Samples votes;
    for (size_t rep = 0; rep < vote_reps; ++rep) {
      Meter::Reading mean;
      for (size_t q = 0; q < frames.size(); ++q)
        if (frames[q].first == route_index) {
          const Scored& f = scored[q];
          mean += {f.wall[rep], f.cpu[rep], f.res.minor_faults[rep], f.res.rss_growth_kb[rep]};
        }
      votes.add(per_frame(mean));
    }

    std::vector<char> hard(n_frames), boundary(n_frames);
    for (size_t k = 0; k < n_frames; ++k) {
      const auto& f = route.frames[k];
      hard[k] = f.boundary || f.degraded || f.occluded;
      boundary[k] = f.boundary;
    }
    // The rates are over the mapped frames (all frames when nothing is withheld).
    const std::vector<int> truth_m = masked(truth, mapped);
    const std::vector<char> hard_m = masked(hard, mapped), boundary_m = masked(boundary, mapped);
    auto rate = [&](const std::vector<int>& l, bool hard_only) {
      return hard_only ? recognition_rate(truth_m, masked(l, mapped), hard_m)
                       : recognition_rate(truth_m, masked(l, mapped));
    };
    // Share of a method's errors on boundary frames (NaN without errors).
    auto boundary_share = [&](const std::vector<int>& l) {
      return error_share(truth_m, masked(l, mapped), boundary_m);
    };
    int n_boundary = 0, n_degraded = 0, n_occluded = 0;
    for (const auto& f : route.frames) {
      n_boundary += f.boundary;
      n_degraded += f.degraded;
      n_occluded += f.occluded;
    }
    const double s1 = rate(single, false), s2 = rate(fwd, false), s3 = rate(vit, false);
    set_metric(rec, "frames", static_cast<double>(n_frames), "");
    set_metric(rec, "places", w.graph.size(), "");
    set_metric(rec, "boundary_frames", n_boundary, "");
    set_metric(rec, "degraded_frames", n_degraded, "");
    set_metric(rec, "occluded_frames", n_occluded, "");
    set_metric(rec, "database_views", static_cast<double>(index.views()), "");
    set_metric(rec, "database_features", static_cast<double>(index.features()), "");
    set_metric(rec, "baum_welch_iterations", model.training_iterations(), "");
    const char* no_frame = mw.any_withheld() ? "no frame of a mapped place on the route" : "empty route";
    set_metric(rec, "single_view_accuracy", s1, no_frame);
    set_metric(rec, "forward_accuracy", s2, no_frame);
    set_metric(rec, "viterbi_accuracy", s3, no_frame);
    set_metric(rec, "forward_gain", s2 - s1, no_frame);
    set_metric(rec, "viterbi_gain", s3 - s1, no_frame);
    const char* no_hard = "no boundary, degraded or occluded frame on the route";
    set_metric(rec, "single_view_accuracy_hard", rate(single, true), no_hard);
    set_metric(rec, "forward_accuracy_hard", rate(fwd, true), no_hard);
    set_metric(rec, "viterbi_accuracy_hard", rate(vit, true), no_hard);
    const char* no_error = "no error on the route";
    set_metric(rec, "single_view_boundary_error_share", boundary_share(single), no_error);
    set_metric(rec, "forward_boundary_error_share", boundary_share(fwd), no_error);
    retrieval_metrics(rec, w.graph, mw, truth, sc);
    if (mw.any_withheld() || model.has_new_place()) {
      new_place_metrics(rec, mw, truth, fwd, model.new_place_probability(msc), model.has_new_place(), K,
                        w.outside_places);
      // Confusion over the mapped places and "new" (last row: withheld places' frames; last column: decided new).
      PlaceGraph g = mw.map;
      g.names.push_back("new");
      auto with_new = [&](std::vector<int> l) {
        for (int& v : l)
          if (v < 0) v = mw.map.size();
        return l;
      };
      rec["confusion"] = confusion_json(g, with_new(truth), with_new(fwd));
      rec["confusion_single_view"] = confusion_json(g, with_new(truth), single);
      rec["confusion_viterbi"] = confusion_json(g, with_new(truth), with_new(vit));
    } else {
      rec["confusion"] = confusion_json(mw.map, truth, fwd);
      rec["confusion_single_view"] = confusion_json(mw.map, truth, single);
      rec["confusion_viterbi"] = confusion_json(mw.map, truth, vit);
    }
    json timing = json::object();
    timing["build"] = timing_json(build_cost);
    timing["build"]["input_size"] = index.views();
    timing["build"]["input_unit"] = "views";
    timing["vote"] = timing_json(votes);
    timing["vote"]["input_size"] = index.features();
    timing["vote"]["input_unit"] = "database features";
    timing["filter_step"] = timing_json(filter_steps);
    timing["viterbi_step"] = timing_json(viterbi_steps);
    timing["filter_step"]["input_size"] = timing["viterbi_step"]["input_size"] = mw.map.size();
    timing["filter_step"]["input_unit"] = timing["viterbi_step"]["input_unit"] = "places";
    rec["timing"] = timing;
  }

  // FAB-MAP's new-place decision: forward labels -1, and P(new) when the model has the state.
  void new_place_metrics(json& rec, const MappedWorld& mw, const std::vector<int>& truth, const std::vector<int>& fwd,
                         const std::vector<double>& p_new, bool has_state, int K, int S) const {
    std::vector<char> truth_new(truth.size()), decided(truth.size());
    for (size_t k = 0; k < truth.size(); ++k) {
      truth_new[k] = truth[k] < 0;
      decided[k] = fwd[k] < 0;
    }
    const NewPlaceScore d = new_place_decisions(truth_new, decided);
    const NewPlaceVisits v = new_place_visits(truth_new, decided);
    const char* no_new = "no frame of a withheld place on the route";
    set_metric(rec, "mapped_places", mw.map.size(), "");
    set_metric(rec, "new_place_frames", d.new_frames, "");
    set_metric(rec, "new_place_visits", v.visits, "");
    set_metric(rec, "new_place_precision", d.precision, "no frame decided new");
    set_metric(rec, "new_place_recall", d.recall, no_new);
    set_metric(rec, "new_place_f1", d.f1, no_new);
    set_metric(rec, "new_place_detection_delay", v.mean_delay, "no visit of a withheld place detected");
    set_metric(rec, "new_place_missed_visits", v.visits - v.detected, "");
    set_metric(rec, "new_place_false_rate", v.false_new_rate, "no frame of a mapped place on the route");
    set_metric(rec, "forward_accuracy_with_new", recognition_rate(truth, fwd), "empty route");
    json info = {{"withheld_places", mw.withheld},
                 {"mapped_places", mw.map.names},
                 {"decision", has_state ? "forward filter: P(new | o_1..t) >= new_place_threshold" : "none"},
                 {"likelihood", !has_state ? "none"
                                : K > 0    ? "sampled places: mean of the first " + std::to_string(K) +
                                              " outside places' C (database: the map and " + std::to_string(S) +
                                              " outside places) + new_place_margin"
                                        : std::string("mean-field place: mean_i C(i) + new_place_margin")},
                 {"sampled_places", K}};
    if (has_state && !p_new.empty()) {
      const PrCurve pr = loop_closure_pr(p_new, truth_new, truth_new);
      set_metric(rec, "new_place_ap", d.new_frames > 0 ? pr.average_precision : kNaN, no_new);
      set_metric(rec, "new_place_recall_at_100_precision", d.new_frames > 0 ? pr.recall_at_full_precision : kNaN,
                 no_new);
      rec["curves"]["new_place_precision_vs_recall"] = {{"x", pr.recall},
                                                        {"y", pr.precision},
                                                        {"threshold", pr.threshold},
                                                        {"x_label", "recall"},
                                                        {"y_label", "precision"}};
    } else {
      set_metric(rec, "new_place_ap", kNaN, "the filter has no new-place state");
      set_metric(rec, "new_place_recall_at_100_precision", kNaN, "the filter has no new-place state");
    }
    rec["new_place"] = info;
  }

  // Recall@N of the single-view ranking and the loop-closure PR curve (mapped
  // frames; a frame of a withheld place has no positive, and is a loop-closure
  // query without a true match).
  void retrieval_metrics(json& rec, const PlaceGraph& g, const MappedWorld& mw, const std::vector<int>& truth,
                         const PlaceScores& sc) const {
    std::vector<std::vector<int>> hops(g.size());
    for (int p = 0; p < g.size(); ++p) hops[p] = hops_from(g, p);
    const int m = mw.map.size();
    std::vector<std::vector<double>> scores;
    std::vector<std::vector<char>> positive;
    std::vector<double> confidence;
    std::vector<char> correct, has_match;
    for (size_t k = 0; k < truth.size(); ++k) {
      scores.emplace_back(sc[k].begin(), sc[k].end());
      // Positives: mapped places within positive_hops of the true place on the world's graph.
      std::vector<char> pos(m, 0);
      if (truth[k] >= 0) {
        const std::vector<int>& h = hops[mw.world[truth[k]]];
        for (int p = 0; p < m; ++p) pos[p] = h[mw.world[p]] >= 0 && h[mw.world[p]] <= positive_hops;
      }
      double sum = 0;
      for (double v : sc[k]) sum += v;
      const int best = argmax(sc[k]);
      confidence.push_back(sum > 0 ? sc[k][best] / sum : 0.0);
      correct.push_back(pos[best]);
      has_match.push_back(truth[k] >= 0);  // the exploration route visits every mapped place
      positive.push_back(std::move(pos));
    }
    const std::vector<int> ns = {1, 5, 10};
    const std::vector<double> r = recall_at_n(scores, positive, ns);
    for (size_t k = 0; k < ns.size(); ++k) set_metric(rec, "recall_at_" + std::to_string(ns[k]), r[k], "empty route");
    const PrCurve pr = loop_closure_pr(confidence, correct, has_match);
    set_metric(rec, "recall_at_100_precision", pr.recall_at_full_precision, "empty route");
    set_metric(rec, "loop_closure_ap", pr.average_precision, "empty route");
    rec["curves"]["loop_closure_precision_vs_recall"] = {{"x", pr.recall},
                                                         {"y", pr.precision},
                                                         {"threshold", pr.threshold},
                                                         {"x_label", "recall"},
                                                         {"y_label", "precision"}};
    rec["retrieval"] = {{"positive_hops", positive_hops},
                        {"ranking", "single-view scores C(i)"},
                        {"confidence", "C(best) / sum C"}};
  }
};

class Places final : public Task {
 public:
  std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet& o,
                                 const Registry& reg) const override {
    check_task_keys(spec, path, "places", {"task", "label", "recognizers", "filters", "dataset", "options"});
    auto plan = std::make_unique<Plan>();
    plan->reg = &reg;
    const PlacesOptions po = places_params().decode(o);
    plan->positive_hops = po.positive_hops;
    plan->withhold = po.withhold;
    plan->withhold_names = split_list(po.withhold_places);
    plan->task_path = path;
    plan->options_path = path + ".options";
    if (o.given("withhold_places") && o.given("withhold"))
      throw InputError(path + ".options.withhold_places", "give 'withhold' or 'withhold_places', not both");
    if (o.given("withhold_places") && plan->withhold_names.empty())
      throw InputError(path + ".options.withhold_places", "no place named");
    for (size_t i = 0; i < plan->withhold_names.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        if (plan->withhold_names[i] == plan->withhold_names[j])
          throw InputError(path + ".options.withhold_places", "place \"" + plan->withhold_names[i] + "\" named twice");
    plan->label = spec.value("label", std::string("places"));
    plan->recognizers = parse_classifier_list<PlaceRecognizer>(spec, "recognizers", path, reg);
    plan->filters = parse_classifier_list<SequenceFilter>(spec, "filters", path, reg);
    for (const auto& f : plan->filters) plan->sampled.push_back(reg.create<SequenceFilter>(f)->sampled_places());
    if (!spec.contains("dataset")) throw InputError(path, "missing \"dataset\"");
    plan->dataset_ref = reg.resolve(spec["dataset"], Kind<PlaceDataset>::name, path + ".dataset");
    plan->dataset = reg.create<PlaceDataset>(plan->dataset_ref);
    // Names the world does not have: caught here, before any case runs, when the dataset knows its places.
    if (!plan->withhold_names.empty()) plan->named_places(plan->dataset->place_names());
    // A filter that averages more outside places than the dataset gives (FAB-MAP's sampled new place).
    for (size_t f = 0; f < plan->filters.size(); ++f)
      if (plan->sampled[f] > plan->dataset->outside_places())
        throw InputError(path + ".filters[" + std::to_string(f) + "]",
                         "reads " + std::to_string(plan->sampled[f]) +
                             " sampled places outside the map (new_place_samples); the dataset gives " +
                             std::to_string(plan->dataset->outside_places()) + " (its option outside_places)");
    return plan;
  }
};

}  // namespace

void register_places(Registry& r) {
  static const metrics::TaskMetrics decls({&metrics::places_metrics()});
  ComponentInfo i;
  i.name = "places";
  i.doc = "place recognition along routes: single-view votes vs HMM filtering (forward) and smoothing (Viterbi)";
  i.origin = "native";
  i.params = places_params().schema();
  i.extra["metrics"] = decls.directions();
  i.extra["summary"] = {{"metrics", json::array({json::array({"single_view_accuracy", "single"}),
                                                 json::array({"forward_accuracy", "forward"}),
                                                 json::array({"viterbi_accuracy", "viterbi"}),
                                                 json::array({"forward_accuracy_hard", "fwd.hard"})})},
                        {"timing", "vote"}};
  i.extra["headline_metrics"] = {"single_view_accuracy", "forward_accuracy", "viterbi_accuracy"};
  r.add<Task>(i, [](const ParamSet&) { return std::make_unique<Places>(); });
}

}  // namespace fb
