// Ranked-list metrics of instance retrieval (harness/metrics/ranking.hpp):
// hand-computed average precision, precision@k and top-1 on small lists,
// with and without ties; tie handling (a constant score gives the positive
// rate, and the order of tied entries never changes a value); agreement with
// matching's average_precision, whose definition the ranking AP reuses.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "harness/core/errors.hpp"
#include "harness/metrics/matching.hpp"
#include "harness/metrics/ranking.hpp"

using namespace fb;

namespace {
constexpr double kEps = 1e-12;  // every expectation below is exact in rationals
}  // namespace

TEST(RetrievalRanking, HandComputedAveragePrecisionWithoutTies) {
  // Relevant at ranks 1, 3, 5 of 5: AP = (1/1 + 2/3 + 3/5) / 3 (hand computation).
  const std::vector<double> s = {0.9, 0.8, 0.7, 0.6, 0.5};
  const std::vector<char> r = {1, 0, 1, 0, 1};
  EXPECT_NEAR(tie_aware_average_precision(s, r), (1.0 + 2.0 / 3 + 3.0 / 5) / 3, kEps);
  // The entries' order in the arrays does not matter, only their scores.
  EXPECT_NEAR(tie_aware_average_precision({0.5, 0.7, 0.9, 0.6, 0.8}, {1, 1, 1, 0, 0}), (1.0 + 2.0 / 3 + 3.0 / 5) / 3,
              kEps);
  // precision@k by hand: 1/1, 1/2, 2/3, 2/4, 3/5.
  const double p[] = {1.0, 0.5, 2.0 / 3, 0.5, 0.6};
  for (int k = 1; k <= 5; ++k) EXPECT_NEAR(tie_aware_precision_at_k(s, r, k), p[k - 1], kEps) << k;
  EXPECT_NEAR(tie_aware_precision_at_k(s, r, 50), 0.6, kEps);  // k clamped to the list
  EXPECT_EQ(tie_aware_top1(s, r), 1.0);
  EXPECT_EQ(tie_aware_top1(s, {0, 1, 1, 1, 1}), 0.0);
}

TEST(RetrievalRanking, HandComputedAveragePrecisionWithTies) {
  // Scores 3, 2, 2, 1 with one relevant entry in the tie and the last relevant:
  // the tie is one threshold step ending at rank 3 (precision 1/3), the last
  // step ends at rank 4 with 2 relevant (2/4): AP = (1 * 1/3 + 1 * 2/4) / 2 =
  // 5/12 (hand computation; scikit-learn's formula sum_n (R_n - R_n-1) P_n
  // over the distinct thresholds 3, 2, 1 gives 0.5 * 1/3 + 0.5 * 2/4, the same).
  EXPECT_NEAR(tie_aware_average_precision({3, 2, 2, 1}, {0, 1, 0, 1}), 5.0 / 12, kEps);
  // Swapping the tied entries changes nothing.
  EXPECT_NEAR(tie_aware_average_precision({3, 2, 2, 1}, {0, 0, 1, 1}), 5.0 / 12, kEps);
  // precision@2 with the tie {1, 2, 3} (one relevant) straddling rank 2:
  // (1 + 1 * 1/3) / 2 = 2/3 (the expected precision over the tie's orders).
  const std::vector<double> s = {2, 1, 1, 1, 0};
  EXPECT_NEAR(tie_aware_precision_at_k(s, {1, 1, 0, 0, 1}, 2), 2.0 / 3, kEps);
  EXPECT_NEAR(tie_aware_precision_at_k(s, {1, 0, 0, 1, 1}, 2), 2.0 / 3, kEps);
  EXPECT_NEAR(tie_aware_precision_at_k(s, {1, 1, 0, 0, 1}, 4), 2.0 / 4, kEps);
  // Top-1 when the true image ties with one distractor at the top: 1/2.
  EXPECT_NEAR(tie_aware_top1({1, 1, 0}, {0, 1, 0}), 0.5, kEps);
  EXPECT_NEAR(tie_aware_top1({1, 1, 0}, {1, 0, 0}), 0.5, kEps);
}

TEST(RetrievalRanking, ConstantScoresGiveThePositiveRate) {
  // A constant score ranks nothing: AP = precision@k = top-1 = 3/10, the
  // positive rate (HPatches issue 16's lesson), wherever the positives sit.
  for (const std::vector<char>& r : {std::vector<char>{1, 1, 1, 0, 0, 0, 0, 0, 0, 0},
                                     std::vector<char>{0, 0, 0, 0, 0, 0, 0, 1, 1, 1}}) {
    const std::vector<double> s(10, 0.25);
    EXPECT_NEAR(tie_aware_average_precision(s, r), 0.3, kEps);
    EXPECT_NEAR(tie_aware_precision_at_k(s, r, 1), 0.3, kEps);
    EXPECT_NEAR(tie_aware_precision_at_k(s, r, 5), 0.3, kEps);
    EXPECT_NEAR(tie_aware_top1(s, r), 0.3, kEps);
  }
}

TEST(RetrievalRanking, PerfectRankingScoresOne) {
  // Every relevant entry above every other: AP 1, precision@(n relevant) 1.
  const std::vector<double> s = {0.1, 5, 4, 0.2, 3};
  const std::vector<char> r = {0, 1, 1, 0, 1};
  EXPECT_EQ(tie_aware_average_precision(s, r), 1.0);
  EXPECT_EQ(tie_aware_precision_at_k(s, r, 3), 1.0);
  EXPECT_EQ(tie_aware_top1(s, r), 1.0);
}

TEST(RetrievalRanking, AgreesWithMatchingAveragePrecision) {
  // The same ranking given to matching's average_precision (lower score first,
  // one region per candidate) gives the same value, ties included.
  const std::vector<double> s = {0.9, 0.7, 0.7, 0.7, 0.4, 0.4, 0.1, 0.05};
  const std::vector<char> r = {0, 1, 0, 1, 1, 0, 0, 1};
  std::vector<Candidate> ranked;
  for (int i = 0; i < 8; ++i) ranked.push_back({static_cast<float>(-s[i]), i, i, r[i] != 0});
  EXPECT_NEAR(tie_aware_average_precision(s, r), average_precision(count_ranking(ranked, 8, 8), 4), kEps);
}

TEST(RetrievalRanking, UndefinedAndBadInput) {
  EXPECT_TRUE(std::isnan(tie_aware_average_precision({1, 2}, {0, 0})));  // nothing relevant
  EXPECT_TRUE(std::isnan(tie_aware_precision_at_k({}, {}, 1)));
  EXPECT_TRUE(std::isnan(tie_aware_precision_at_k({1}, {1}, 0)));
  EXPECT_TRUE(std::isnan(tie_aware_top1({}, {})));
  EXPECT_THROW(tie_aware_average_precision({1, 2}, {1}), PreconditionError);
  EXPECT_THROW(tie_aware_precision_at_k({std::nan("")}, {1}, 1), PreconditionError);
  EXPECT_NEAR(mean_of_defined({0.5, std::nan(""), 1.0}), 0.75, kEps);
  EXPECT_TRUE(std::isnan(mean_of_defined({std::nan("")})));
}
