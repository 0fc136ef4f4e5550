#pragma once
// Place recognition classifiers (registry kind "classifier"), after the
// seed's vision-based topological localisation (J. Kosecka et al., CVPR 2003):
//  - a PlaceRecognizer (role "place-recognizer", e.g. place-votes) builds a
//    database from the exploration route and labels single views by
//    per-place scores C(i) >= 0 (matched features);
//  - a SequenceFilter (role "sequence-filter", e.g. hmm) turns the scores of
//    a sequence of views into per-frame places using the place graph.
// Both are kind "classifier"; ComponentInfo::extra["role"] tells them apart
// (other classifier families, such as issue 6's codebook k-NN and MRF, add
// their own interface headers and roles beside these). Const after
// construction; every method may be called concurrently.
#include <opencv2/core.hpp>

#include <memory>
#include <vector>

#include "classifiers/hmm.hpp"
#include "datasets/places.hpp"
#include "harness/core/registry.hpp"

namespace fb {

// Per-frame scores: scores[t][i] = C(i) for frame t (matched features per place).
using PlaceScores = std::vector<std::vector<double>>;

class PlaceIndex {
 public:
  virtual ~PlaceIndex() = default;
  virtual int places() const = 0;
  virtual size_t views() const = 0;     // representative views in the database
  virtual size_t features() const = 0;  // descriptors in the database
  // C(i) for one view (8-bit gray): features of the view matched to place i.
  virtual std::vector<double> scores(const cv::Mat& gray) const = 0;
};

class PlaceRecognizer {
 public:
  virtual ~PlaceRecognizer() = default;
  // Throws std::invalid_argument when a place has no frame on the route.
  virtual std::unique_ptr<PlaceIndex> build(const PlaceRoute& exploration, int n_places) const = 0;
};

class SequenceModel {
 public:
  virtual ~SequenceModel() = default;
  // Forward filtering: the most probable place of each frame given the frames so far.
  virtual std::vector<int> filter(const PlaceScores& s) const = 0;
  // Smoothing: the most likely place sequence (Viterbi).
  virtual std::vector<int> smooth(const PlaceScores& s) const = 0;
  // Baum-Welch iterations run while fitting (0 when not learned).
  virtual int training_iterations() const { return 0; }
  // FAB-MAP's "new place" hypothesis (classifiers/new_place.hpp): a model
  // with that state labels a frame -1 in filter() and smooth() when it
  // decides "a place not in the map", and gives P(new | o_1..t) per frame
  // (forward filtering). Without it: false and an empty vector.
  virtual bool has_new_place() const { return false; }
  virtual std::vector<double> new_place_probability(const PlaceScores&) const { return {}; }
};

class SequenceFilter {
 public:
  virtual ~SequenceFilter() = default;
  // `training`: scores of unlabelled routes (for learning transitions).
  virtual std::unique_ptr<SequenceModel> fit(const PlaceGraph& g, const std::vector<PlaceScores>& training) const = 0;
  // FAB-MAP's sampled new-place likelihood: how many of the world's training
  // places outside the map (PlaceWorld::outside) the filter reads. When K > 0,
  // every score row given to fit() and to the model holds the n mapped
  // places' C(i) followed by the C of the first K outside places, all from
  // one database of the mapped and the outside places (the places task builds
  // it with the same recognizer); 0: rows of the n mapped places only.
  virtual int sampled_places() const { return 0; }
};

template <>
struct Kind<PlaceRecognizer> {
  static constexpr const char* name = "classifier";
  static constexpr const char* what = "place recognizer";
};
template <>
struct Kind<SequenceFilter> {
  static constexpr const char* name = "classifier";
  static constexpr const char* what = "sequence filter";
};
// Values of ComponentInfo::extra["role"].
inline constexpr const char* kRolePlaceRecognizer = "place-recognizer";
inline constexpr const char* kRoleSequenceFilter = "sequence-filter";

// Index of the largest score (ties to the lowest index; -1 when empty).
int argmax(const std::vector<double>& v);
// The seed's observation likelihood P(o | L = i) = (C(i) + prior) / Σ_j (C(j) + prior);
// prior > 0 keeps a view that matched nothing from ruling a place out.
std::vector<double> vote_likelihood(const std::vector<double>& counts, double prior);

}  // namespace fb
