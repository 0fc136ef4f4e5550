#pragma once
// The "new place" hypothesis of FAB-MAP (M. Cummins and P. Newman, "FAB-MAP:
// Probabilistic localization and mapping in the space of appearance", IJRR
// 27(6), 2008, §IV-B/C) added to the place HMM (classifiers/hmm.hpp): beside
// the n mapped places, one extra state stands for "a place not in the map".
//  - Observation: the new place's vote count is that of the mean-field place
//    (FAB-MAP approximates P(Z | new) by an average place model): the mean of
//    the view's per-place counts C(i), plus `margin` votes; its likelihood
//    follows vote_likelihood like the mapped places' (count + prior, normalised).
//    A view of a mapped place, with one count far above the rest, keeps that
//    place; a view that matches every place at the chance level goes to "new".
//  - Motion: from a mapped place, `enter` of the mass goes to "new" (FAB-MAP's
//    prior that the next observation comes from a new place), the rest follows
//    the map's HMM (PlaceHmm::from_graph: stay, neighbours, teleport); from
//    "new", `stay_new` stays and the rest returns uniformly to the mapped places
//    (the map does not say where an unexplored place leads).
//  - Decision: frame t is a new place when P(new | o_1..t) >= `threshold`
//    (forward filtering); otherwise the most probable mapped place.
// FAB-MAP's two approximations of P(Z | new), both on the vote counts C(i)
// of the seed's recognizer (not on FAB-MAP's Chow-Liu appearance model):
//  - mean-field (the average place): the new place's count is the mean of
//    the frame's mapped counts C(i), plus `margin`;
//  - sampled (§IV-C: the mean of P(Z | L_k) over place models L_k drawn from
//    training data outside the map): the places task scores each frame
//    against a database of the mapped places and K training places that are
//    not on the map (PlaceWorld::outside, same recognizer, same vote model);
//    the new place's count is the mean of those K counts, plus `margin`. A
//    view of a mapped place puts its votes on that place, not on the outside
//    ones, so unlike the mean-field count it does not lift P(new).
// The "hmm" classifier's `new_place` option (classifiers/hmm.cpp) builds the
// model from the functions below (new_place_likelihood: mean-field or sampled).
#include <vector>

#include "classifiers/hmm.hpp"

namespace fb {

struct NewPlaceOptions {
  double stay = 0.7, teleport = 0.02;  // the mapped places' HMM (PlaceHmm::from_graph)
  double enter = 0.05;                 // P(mapped -> new) per frame
  double stay_new = 0.7;               // P(new -> new)
  double prior = 1.0;                  // vote_likelihood's count prior
  double margin = 2.0;                 // votes above the mean-field place's count
  double threshold = 0.5;              // decide "new" at P(new) >= threshold
};

struct NewPlaceResult {
  std::vector<double> p_new;  // P(new | o_1..t), per frame
  std::vector<int> place;     // decided place per frame; -1: new place
};

// The (n+1)-state HMM: `known`'s n places, then the new place (state n):
// mapped -> new with `enter`, new -> new with `stay_new`, new -> each mapped
// place (1 - stay_new) / n; initial: (1 - enter) x known's, enter for new.
PlaceHmm with_new_place(const PlaceHmm& known, double enter, double stay_new);
// The counts of one frame with the mean-field place's appended: mean_i C(i) + margin.
std::vector<double> with_mean_field_place(std::vector<double> counts, double margin);
// The sampled place's: `counts` holds n mapped counts then K >= 1 counts of
// outside places; returns the n mapped counts and mean_k C(outside k) + margin.
std::vector<double> with_sampled_place(const std::vector<double>& counts, int n, double margin);

// scores[t][i] = C(i) of frame t over the n mapped places of `neighbours`.
// Throws std::invalid_argument for a row of the wrong size or an option out of (0, 1).
NewPlaceResult filter_new_place(const std::vector<std::vector<int>>& neighbours,
                                const std::vector<std::vector<double>>& scores, const NewPlaceOptions& o);

}  // namespace fb
