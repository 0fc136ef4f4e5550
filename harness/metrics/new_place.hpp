#pragma once
// Scoring the "new place" decision (classifiers/new_place.hpp) on a route
// that enters places the map does not hold: a frame of such a place is a
// positive. At the decision threshold: precision = frames decided new that
// are new / frames decided new, recall = frames decided new that are new /
// new frames, F1 their harmonic mean; over every threshold of P(new) the
// precision-recall curve, its AP and the recall at 100% precision, as
// loop_closure_pr (harness/metrics/places.hpp) defines them (FAB-MAP's
// evaluation of its decisions).
#include <vector>

#include "harness/metrics/places.hpp"

namespace fb {

struct NewPlaceScore {
  int new_frames = 0, decided_new = 0, true_positives = 0;
  double precision = 0, recall = 0, f1 = 0;  // NaN when undefined (no decision / no new frame)
  PrCurve pr;
};
NewPlaceScore new_place_score(const std::vector<char>& truth_new, const std::vector<double>& p_new, double threshold);
// The same counts, precision, recall and F1 from the decisions themselves
// (decided_new[t]: the filter labelled frame t new); pr stays empty.
NewPlaceScore new_place_decisions(const std::vector<char>& truth_new, const std::vector<char>& decided_new);

// Entering unexplored places: a visit is a maximal run of consecutive new
// frames; it is detected when a frame of the run is decided new, and its
// delay is the number of frames from the run's first frame to the first
// decided one (0: detected on entering). mean_delay over detected visits
// (NaN when none); false_new_rate = mapped frames decided new / mapped frames
// (NaN without a mapped frame).
struct NewPlaceVisits {
  int visits = 0, detected = 0, mapped_frames = 0, false_new = 0;
  double mean_delay = 0, false_new_rate = 0;
};
NewPlaceVisits new_place_visits(const std::vector<char>& truth_new, const std::vector<char>& decided_new);

}  // namespace fb
