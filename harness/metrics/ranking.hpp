#pragma once
// Ranked-list metrics of instance retrieval (Sivic & Zisserman, ICCV 2003;
// Philbin et al., CVPR 2007; Schmid's instance-level recognition slides,
// seed 001): scores[i] ranks database entry i for one query (higher first);
// relevant[i] says whether entry i is a true answer. Every metric is
// tie-aware: equal scores carry no order, so the order of tied entries
// (index order, or any other) never changes a value.
#include <vector>

namespace fb {

// Non-interpolated average precision over the ranking, ties as one threshold
// step: AP = sum_g (relevant_g / n_relevant) * (relevant ranked up to the end
// of g / entries up to the end of g), the definition of average_precision()
// in harness/metrics/matching.hpp (scikit-learn's average_precision_score),
// which this reuses. A constant score gives the positive rate, not 1. NaN
// when no entry is relevant.
double tie_aware_average_precision(const std::vector<double>& scores, const std::vector<char>& relevant);

// Precision among the first k entries, ties averaged: the run of equal
// scores that straddles rank k contributes its relevant share times the
// slots it fills (the expected precision over the orders of the tie).
// k is clamped to the list's length; NaN for an empty list or k < 1.
double tie_aware_precision_at_k(const std::vector<double>& scores, const std::vector<char>& relevant, int k);

// Whether the first entry is relevant, ties averaged: the relevant share of
// the entries tied at the highest score (1 when the true image alone ranks
// first, 0.5 when it ties with one distractor). NaN for an empty list.
double tie_aware_top1(const std::vector<double>& scores, const std::vector<char>& relevant);

// Mean of the values that are not NaN; NaN when there is none.
double mean_of_defined(const std::vector<double>& values);

}  // namespace fb
