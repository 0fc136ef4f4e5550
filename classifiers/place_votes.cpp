// place-votes: single-view place recognition by SIFT feature votes, after
// J. Kosecka, L. Zhou, P. Barber, Z. Duric, "Qualitative image based
// localization in indoor environments", CVPR 2003, as the seed (P.
// Robertson, "Introduction to SLAM, Part II") summarises it:
//  - the database: for every place, `views_per_place` representative views of
//    the exploration route (spread evenly over the place's sub-sequence, or
//    its first frames) with their SIFT features (sift.opencv keypoints and
//    descriptors, `nfeatures` strongest);
//  - matching "place" (default): each query feature finds the "discriminative
//    nearest neighbour" (seed, slide 27): its nearest database feature, kept
//    when closer than ratio x the nearest feature of any *other* place (Lowe's
//    ratio test with the second neighbour taken from another place, so the
//    several views of one place do not veto each other); it votes for that
//    place, and C(i) = the features voting for place i;
//  - matching "view": the ratio test d1 < ratio·d2 against every
//    representative view separately (Kosecka's per-view scores); C(i) = the
//    most features matched to one view of place i (aggregate "max", the
//    seed's "location with the maximum number of matches"), or the sum;
//    brute force nearest neighbours: descriptors/matching.hpp;
//  - the label is argmax_i C(i); P(o | L = i) = C(i) / Σ_j C(j) (seed, slide
//    32) is what the hmm filter reads (vote_likelihood, with a count prior).
// Deviation: Kosecka et al. pick representative views by clustering the
// exploration sequence; here the partition into places is the ground truth
// and the views are chosen by position.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "classifiers/place_recognition.hpp"
#include "descriptors/descriptor2d.hpp"
#include "descriptors/matching.hpp"
#include "detectors/detector2d.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {

int argmax(const std::vector<double>& v) {
  int a = v.empty() ? -1 : 0;
  for (size_t i = 1; i < v.size(); ++i)
    if (v[i] > v[a]) a = static_cast<int>(i);
  return a;
}

std::vector<double> vote_likelihood(const std::vector<double>& counts, double prior) {
  std::vector<double> p(counts.size());
  double s = 0;
  for (size_t i = 0; i < counts.size(); ++i) s += (p[i] = counts[i] + prior);
  if (s > 0)
    for (double& v : p) v /= s;
  return p;
}

namespace {

struct VoteOptions {
  enum class Selection { Spread, First };
  enum class Matching { Place, View };  // place: the discriminative nearest neighbour over places
  enum class Aggregate { Max, Sum };
  int nfeatures = 200;
  int views_per_place = 3;
  Selection selection = Selection::Spread;
  double ratio = 0.8;
  Matching matching = Matching::Place;
  Aggregate aggregate = Aggregate::Max;
};

const ParamBinding<VoteOptions>& vote_params() {
  using O = VoteOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("nfeatures", &O::nfeatures, 10, 100000, "SIFT keypoints kept per view (sift.opencv nfeatures)")
          .integer("views_per_place", &O::views_per_place, 1, 1000,
                   "representative views per place taken from the exploration route")
          .choice("selection", &O::selection,
                  EnumTable<O::Selection>{{"spread", O::Selection::Spread}, {"first", O::Selection::First}},
                  "spread: views evenly over the place's sub-sequence; first: its first frames")
          .number("ratio", &O::ratio, 0.05, 1.0, "ratio test: a feature matches a view when d1 < ratio * d2")
          .choice("matching", &O::matching,
                  EnumTable<O::Matching>{{"place", O::Matching::Place}, {"view", O::Matching::View}},
                  "place: a feature votes for its nearest place if closer than ratio x the nearest other place; "
                  "view: ratio test against each representative view separately")
          .choice("aggregate", &O::aggregate,
                  EnumTable<O::Aggregate>{{"max", O::Aggregate::Max}, {"sum", O::Aggregate::Sum}},
                  "matching=view: C(i) from place i's views: best view, or all");
  return b;
}

class VoteIndex final : public PlaceIndex {
 public:
  VoteIndex(VoteOptions o, int n, std::shared_ptr<const Detector2D> det, std::shared_ptr<const Descriptor2D> desc)
      : o_(o), n_(n), det_(std::move(det)), desc_(std::move(desc)) {}
  int places() const override { return n_; }
  size_t views() const override { return view_place_.size(); }
  size_t features() const override {
    size_t k = 0;
    for (const auto& d : view_desc_) k += d.rows;
    return k;
  }
  cv::Mat describe(const cv::Mat& gray) const { return desc_->compute(gray, det_->detect(gray)).descriptors; }
  void add_view(int place, const cv::Mat& gray) {
    view_place_.push_back(place);
    view_desc_.push_back(describe(gray));
    if (place_desc_.empty()) place_desc_.resize(n_);
    if (view_desc_.back().rows == 0) return;
    if (place_desc_[place].empty()) place_desc_[place] = view_desc_.back().clone();
    else cv::vconcat(place_desc_[place], view_desc_.back(), place_desc_[place]);
  }
  // After the last add_view: every place's and every view's descriptors
  // stacked once, so scoring a view is one matrix product (knn2_segments).
  void finish() {
    auto stack = [](const std::vector<cv::Mat>& parts, cv::Mat& all, std::vector<int>& starts) {
      starts.assign(1, 0);
      std::vector<cv::Mat> rows;
      for (const auto& d : parts) {
        if (d.rows > 0) rows.push_back(d);
        starts.push_back(starts.back() + d.rows);
      }
      if (!rows.empty()) cv::vconcat(rows, all);
    };
    if (place_desc_.empty()) place_desc_.resize(n_);
    stack(place_desc_, place_all_, place_starts_);
    stack(view_desc_, view_all_, view_starts_);
  }
  std::vector<double> scores(const cv::Mat& gray) const override {
    std::vector<double> c(n_, 0.0);
    const cv::Mat q = describe(gray);
    if (q.rows == 0) return c;
    if (o_.matching == VoteOptions::Matching::Place) {
      // Nearest feature of each place; a feature votes for the nearest place
      // when it is closer than ratio x the nearest feature of any other place.
      // (knn2_segments: the nearest feature of every place in one product; the
      // same distances and order as one knn2 per place.)
      const float inf = std::numeric_limits<float>::infinity();
      std::vector<float> best(q.rows, inf), second(q.rows, inf);
      std::vector<int> arg(q.rows, -1);
      if (place_all_.rows == 0) return c;
      const SegmentKnn2 k = knn2_segments(q, place_all_, place_starts_, desc_->distance());
      for (int p = 0; p < n_; ++p) {
        for (int i = 0; i < q.rows; ++i) {
          const size_t at = static_cast<size_t>(i) * n_ + p;
          if (k.nn1[at] < 0) continue;
          const float d = k.d1[at];
          if (d < best[i]) {
            second[i] = best[i];
            best[i] = d;
            arg[i] = p;
          } else if (d < second[i]) {
            second[i] = d;
          }
        }
      }
      for (int i = 0; i < q.rows; ++i)
        if (arg[i] >= 0 && (std::isinf(second[i]) || best[i] < o_.ratio * second[i])) c[arg[i]] += 1;
      return c;
    }
    if (view_all_.rows == 0) return c;
    const SegmentKnn2 k = knn2_segments(q, view_all_, view_starts_, desc_->distance());
    const size_t V = view_desc_.size();
    for (size_t v = 0; v < V; ++v) {
      if (view_desc_[v].rows == 0) continue;
      int m = 0;
      for (int i = 0; i < q.rows; ++i) {
        const size_t at = i * V + v;
        if (k.nn1[at] >= 0 && (std::isinf(k.d2[at]) || k.d1[at] < o_.ratio * k.d2[at])) ++m;
      }
      double& ci = c[view_place_[v]];
      ci = o_.aggregate == VoteOptions::Aggregate::Sum ? ci + m : std::max(ci, static_cast<double>(m));
    }
    return c;
  }

 private:
  VoteOptions o_;
  int n_;
  std::shared_ptr<const Detector2D> det_;
  std::shared_ptr<const Descriptor2D> desc_;
  std::vector<int> view_place_;
  std::vector<cv::Mat> view_desc_;
  std::vector<cv::Mat> place_desc_;  // the views of each place, stacked
  cv::Mat place_all_, view_all_;     // every place's / view's rows stacked (finish)
  std::vector<int> place_starts_, view_starts_;
};

class PlaceVotes final : public PlaceRecognizer {
 public:
  // The SIFT detector and descriptor come from the registry this recognizer was built from.
  PlaceVotes(VoteOptions o, const Registry& reg) : o_(o) {
    det_ = reg.create<Detector2D>(
        reg.resolve(json{{"name", "sift.opencv"}, {"params", {{"nfeatures", o_.nfeatures}}}}, "detector2d", "$"));
    desc_ = reg.create<Descriptor2D>(reg.resolve("sift.opencv", "descriptor2d", "$"));
  }
  std::unique_ptr<PlaceIndex> build(const PlaceRoute& route, int n) const override {
    std::vector<std::vector<int>> frames(n);
    for (size_t k = 0; k < route.frames.size(); ++k) {
      const int p = route.frames[k].place;
      if (p < 0 || p >= n)
        precondition_failed("exploration frame " + std::to_string(k) + ": place " + std::to_string(p) +
                            " out of range");
      frames[p].push_back(static_cast<int>(k));
    }
    auto index = std::make_unique<VoteIndex>(o_, n, det_, desc_);
    for (int p = 0; p < n; ++p) {
      const auto& f = frames[p];
      if (f.empty()) precondition_failed("place " + std::to_string(p) + " has no frame on the exploration route");
      const int m = std::min<int>(o_.views_per_place, static_cast<int>(f.size()));
      for (int k = 0; k < m; ++k) {
        // spread: the centres of m equal parts of the sub-sequence.
        const bool spread = o_.selection == VoteOptions::Selection::Spread;
        const size_t at = spread ? static_cast<size_t>((2 * k + 1) * f.size() / (2 * m)) : static_cast<size_t>(k);
        index->add_view(p, route.frames[f[at]].gray);
      }
    }
    index->finish();
    return index;
  }

 private:
  VoteOptions o_;
  std::shared_ptr<const Detector2D> det_;
  std::shared_ptr<const Descriptor2D> desc_;
};

}  // namespace

void register_place_votes(Registry& r) {
  ComponentInfo i;
  i.name = "place-votes";
  i.doc = "single-view place recognition: SIFT features of representative views, ratio-test votes (Kosecka 2003)";
  i.origin = "native";
  i.extra["role"] = kRolePlaceRecognizer;
  i.params = vote_params().schema();
  i.check = [](const ParamSet& p, const std::string& path) {
    if (p.get_string("matching") != "view" && p.given("aggregate"))
      throw InputError(path + ".aggregate", "'aggregate' only applies with matching \"view\"");
  };
  r.add<PlaceRecognizer>(i, [](const ParamSet& p, const Registry& reg) {
    return std::make_unique<PlaceVotes>(vote_params().decode(p), reg);
  });
}

}  // namespace fb
