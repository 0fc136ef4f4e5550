// The native HMMs against the seed's worked example (P. Robertson,
// "Introduction to SLAM, Part II", slides 9-13): two states a (start) and b,
// each arc emitting 0 or 1, output 1, 1, 1, 0. Forward probabilities,
// Viterbi's most likely sequences, Baum-Welch's monotone cross-entropy, the
// one-state counting example (01010210 -> 0.5, 0.375, 0.125); the
// state-emission form used for localisation; no underflow on long routes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "classifiers/hmm.hpp"

using namespace fb;

namespace {

enum { A = 0, B = 1 };

ArcHmm seed_example() {
  ArcHmm h(2, 2, A);
  h.arc(A, A, 0) = 0.4;
  h.arc(A, A, 1) = 0.2;
  h.arc(A, B, 0) = 0.3;
  h.arc(A, B, 1) = 0.1;
  h.arc(B, A, 0) = 0.2;
  h.arc(B, A, 1) = 0.1;
  h.arc(B, B, 0) = 0.2;
  h.arc(B, B, 1) = 0.5;
  return h;
}

const std::vector<int> kOutput{1, 1, 1, 0};

std::string letters(const std::vector<int>& p) {
  std::string s;
  for (int q : p) s += q == A ? 'a' : 'b';
  return s;
}

}  // namespace

TEST(ArcHmm, SeedForwardProbabilities) {
  const ArcHmm h = seed_example();
  const auto f = h.forward(kOutput);
  // Seed, slide 11 (t = 1..5: after ε, 1, 11, 111, 1110).
  const double alpha_a[] = {1.0, 0.2, 0.05, 0.017, 0.0148};
  const double alpha_b[] = {0.0, 0.1, 0.07, 0.04, 0.0131};
  const double prefix[] = {1.0, 0.3, 0.12, 0.057, 0.0279};
  ASSERT_EQ(f.alpha_hat.size(), 5u);
  for (size_t t = 0; t < 5; ++t) {
    EXPECT_NEAR(f.alpha(t, A), alpha_a[t], 1e-12) << "t=" << t + 1;
    EXPECT_NEAR(f.alpha(t, B), alpha_b[t], 1e-12) << "t=" << t + 1;
    EXPECT_NEAR(std::exp(f.log_prob[t]), prefix[t], 1e-12) << "t=" << t + 1;
    EXPECT_NEAR(f.alpha_hat[t][A] + f.alpha_hat[t][B], 1.0, 1e-12);  // scaled per step
  }
}

TEST(ArcHmm, SeedViterbiSequences) {
  const ArcHmm h = seed_example();
  const auto v = h.viterbi(kOutput);
  // Seed, slide 9: the most likely sequence ending in each state.
  const char* seq_a[] = {"a", "aa", "aaa", "aaaa", "abbba"};
  const double p_a[] = {1.0, 0.2, 0.04, 0.008, 0.005};
  const char* seq_b[] = {"", "ab", "abb", "abbb", "abbbb"};
  const double p_b[] = {0.0, 0.1, 0.05, 0.025, 0.005};
  for (size_t t = 0; t < 5; ++t) {
    EXPECT_EQ(letters(v.path(t, A)), seq_a[t]);
    EXPECT_NEAR(std::exp(v.log_delta[t][A]), p_a[t], 1e-12);
    EXPECT_NEAR(std::exp(v.log_delta[t][B]), p_b[t], 1e-12);
    if (t > 0) EXPECT_EQ(letters(v.path(t, B)), seq_b[t]);
  }
  EXPECT_TRUE(std::isinf(v.log_delta[0][B]));  // b cannot be the start
}

TEST(ArcHmm, BaumWelchNeverDecreasesLikelihoodAndStopsBelowEpsilon) {
  ArcHmm h = seed_example();
  const std::vector<std::vector<int>> training{{1, 1, 1, 0}, {0, 1, 1, 0, 0, 1, 0, 1, 1, 1}};
  const double eps = 1e-6;
  const auto r = h.baum_welch(training, eps, 500);
  ASSERT_GE(r.cross_entropy.size(), 2u);
  for (size_t k = 1; k < r.cross_entropy.size(); ++k)
    EXPECT_LE(r.cross_entropy[k], r.cross_entropy[k - 1] + 1e-12) << "iteration " << k;
  EXPECT_TRUE(r.converged);
  const size_t m = r.cross_entropy.size();
  EXPECT_LT(r.cross_entropy[m - 2] - r.cross_entropy[m - 1], eps);
  if (m >= 3) EXPECT_GE(r.cross_entropy[m - 3] - r.cross_entropy[m - 2], eps);
  EXPECT_LT(r.cross_entropy.back(), r.cross_entropy.front() - 0.01);  // it learned something
  // The arcs leaving each state still sum to 1.
  for (int i : {A, B}) {
    double s = 0;
    for (int j : {A, B})
      for (int k : {0, 1}) s += h.arc(i, j, k);
    EXPECT_NEAR(s, 1.0, 1e-12);
  }
  // One step on the seed example alone raises P(1110) above 0.0279.
  ArcHmm one = seed_example();
  one.baum_welch({kOutput}, 0, 1);
  EXPECT_GT(std::exp(one.forward(kOutput).log_prob.back()), 0.0279);
}

TEST(ArcHmm, SeedVisibleCountingExample) {
  // Seed, slide 12: one state a emitting 0, 1, 2; training 01010210 gives
  // 0: 4/8 = 0.5, 1: 3/8 = 0.375, 2: 1/8 = 0.125 (relative frequencies) in one step.
  ArcHmm h(1, 3, 0);
  for (int k = 0; k < 3; ++k) h.arc(0, 0, k) = 1.0 / 3;
  const auto r = h.baum_welch({{0, 1, 0, 1, 0, 2, 1, 0}}, 1e-9, 10);
  EXPECT_NEAR(h.arc(0, 0, 0), 0.5, 1e-12);
  EXPECT_NEAR(h.arc(0, 0, 1), 0.375, 1e-12);
  EXPECT_NEAR(h.arc(0, 0, 2), 0.125, 1e-12);
  EXPECT_EQ(r.iterations, 2);  // the second pass changes nothing
  EXPECT_TRUE(r.converged);
}

TEST(ArcHmm, BadInput) {
  EXPECT_THROW(ArcHmm(0, 2, 0), std::invalid_argument);
  EXPECT_THROW(ArcHmm(2, 2, 2), std::invalid_argument);
  const ArcHmm h = seed_example();
  EXPECT_THROW(h.forward({0, 2}), std::invalid_argument);
  EXPECT_THROW(h.viterbi({-1}), std::invalid_argument);
  ArcHmm z(2, 2, 0);  // every arc 0: the training sequence is impossible
  EXPECT_THROW(z.baum_welch({{0}}, 1e-3, 5), std::invalid_argument);
  EXPECT_THROW(z.baum_welch({}, 1e-3, 5), std::invalid_argument);
}

TEST(PlaceHmm, SeedLocalisationFormula) {
  // P(L_t = i | o_1..t) ∝ P(o_t | i) Σ_j A(i, j) P(L_t−1 = j | o_1..t−1), by hand.
  const std::vector<double> a{0.7, 0.3, 0.0,  //
                              0.2, 0.6, 0.2,  //
                              0.0, 0.5, 0.5};
  const PlaceHmm h(3, a, {1.0 / 3, 1.0 / 3, 1.0 / 3});
  const Likelihoods lik{{0.5, 0.3, 0.2}, {0.1, 0.1, 0.8}};
  const auto post = h.filter(lik);
  std::vector<double> p0{0.5, 0.3, 0.2};  // uniform prior x likelihood, normalised
  std::vector<double> pred(3, 0.0), p1(3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) pred[i] += a[j * 3 + i] * p0[j];
  double s = 0;
  for (int i = 0; i < 3; ++i) s += (p1[i] = lik[1][i] * pred[i]);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(post[0][i], p0[i], 1e-12);
    EXPECT_NEAR(post[1][i], p1[i] / s, 1e-12);
  }
}

TEST(PlaceHmm, LongRoutesDoNotUnderflow) {
  // 100,000 frames whose likelihoods are all tiny: the unscaled α would be
  // ~1e-300000; the scaled filter stays normalised and finite.
  const PlaceHmm h = PlaceHmm::from_graph({{1}, {0, 2}, {1, 3}, {2}}, 0.9, 0.01);
  std::mt19937_64 g(3);
  Likelihoods lik(100000, std::vector<double>(4));
  std::vector<int> truth(lik.size());
  int place = 0;
  for (size_t t = 0; t < lik.size(); ++t) {
    if (g() % 10 == 0) place = std::clamp(place + (g() % 2 ? 1 : -1), 0, 3);
    truth[t] = place;
    for (int i = 0; i < 4; ++i) lik[t][i] = 1e-5 * (i == place ? 0.6 : 0.4 / 3);
  }
  double ll = 0;
  const auto post = h.filter(lik, &ll);
  EXPECT_TRUE(std::isfinite(ll));
  EXPECT_LT(ll, -1e6);  // ln of ~1e-500000
  for (size_t t = 0; t < post.size(); t += 997) {
    double s = 0;
    for (double v : post[t]) {
      EXPECT_TRUE(std::isfinite(v));
      s += v;
    }
    EXPECT_NEAR(s, 1.0, 1e-9);
  }
  const auto path = h.viterbi(lik);
  ASSERT_EQ(path.size(), lik.size());
  int ok = 0;
  for (size_t t = 0; t < path.size(); ++t) ok += path[t] == truth[t];
  EXPECT_GT(ok, 0.6 * path.size());
  // The arc form, 20,000 symbols.
  ArcHmm a = seed_example();
  std::vector<int> w(20000);
  for (auto& x : w) x = static_cast<int>(g() % 2);
  const auto f = a.forward(w);
  EXPECT_TRUE(std::isfinite(f.log_prob.back()));
  EXPECT_LT(f.log_prob.back(), -1000);
}

TEST(PlaceHmm, BaumWelchLearnsTransitionsMonotonically) {
  // Truth: the chain stays with probability 0.95; start from 0.5.
  const PlaceHmm truth_model = PlaceHmm::from_graph({{1}, {0, 2}, {1}}, 0.95, 0.0);
  std::mt19937_64 g(11);
  std::vector<Likelihoods> training(3);
  for (auto& lik : training) {
    int place = 0;
    for (int t = 0; t < 400; ++t) {
      std::uniform_real_distribution<double> u(0, 1);
      if (u(g) > truth_model.trans(place, place)) place = place == 1 ? (g() % 2 ? 0 : 2) : 1;
      std::vector<double> l(3, 0.2);
      l[place] = 0.6;
      lik.push_back(l);
    }
  }
  PlaceHmm h = PlaceHmm::from_graph({{1}, {0, 2}, {1}}, 0.5, 0.0);
  const auto r = h.baum_welch(training, 1e-6, 200);
  for (size_t k = 1; k < r.cross_entropy.size(); ++k) EXPECT_LE(r.cross_entropy[k], r.cross_entropy[k - 1] + 1e-12);
  EXPECT_GT(h.trans(0, 0), 0.85);
  EXPECT_GT(h.trans(1, 1), 0.85);
  EXPECT_EQ(h.trans(0, 2), 0.0);  // zero transitions stay zero
}

TEST(PlaceHmm, BadInput) {
  EXPECT_THROW(PlaceHmm(2, {0.5, 0.5, 0.5}, {0.5, 0.5}), std::invalid_argument);
  EXPECT_THROW(PlaceHmm(2, {0.5, 0.6, 0.5, 0.5}, {0.5, 0.5}), std::invalid_argument);
  EXPECT_THROW(PlaceHmm::from_graph({}, 0.5, 0), std::invalid_argument);
  EXPECT_THROW(PlaceHmm::from_graph({{1}, {0}}, 1.5, 0), std::invalid_argument);
  const PlaceHmm h = PlaceHmm::from_graph({{1}, {0}}, 0.8, 0.0);
  EXPECT_THROW(h.filter({{0.5}}), std::invalid_argument);
  EXPECT_THROW(h.filter({{0.5, -1}}), std::invalid_argument);
  EXPECT_THROW(h.filter({{0.0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(h.viterbi({{0.5, NAN}}), std::invalid_argument);
  EXPECT_TRUE(h.filter({}).empty());
}
