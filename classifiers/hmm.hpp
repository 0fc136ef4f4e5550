#pragma once
// Discrete hidden Markov models, written natively (small and exact). Two
// forms, both from the seed (P. Robertson, "Introduction to SLAM, Part II",
// after L. Rabiner, "A tutorial on hidden Markov models", Proc. IEEE 77(2),
// 1989, and J. Kosecka et al., "Qualitative image based localization in
// indoor environments", CVPR 2003):
//  - ArcHmm: emissions on arcs, as the seed's worked example: P(s_i -w-> s_j)
//    is the probability of moving from s_i to s_j emitting w; for each i the
//    arcs leaving s_i sum to 1 over (j, w). Forward, Viterbi, Baum-Welch.
//  - PlaceHmm: emissions on states, as localisation uses them:
//    P(L_t = i | o_1..t) ∝ P(o_t | L_t = i) · Σ_j A(i, j) P(L_t−1 = j | o_1..t−1)
//    with per-frame observation likelihoods supplied by the caller.
// Both scale α per step (Rabiner §V.A) so routes of any length never
// underflow; Viterbi works in log space.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fb {

// Per-frame observation likelihoods: lik[t][i] = P(o_t | L_t = i) (up to a
// per-frame factor, which cancels).
using Likelihoods = std::vector<std::vector<double>>;

struct BaumWelchResult {
  // Cross-entropy -(1/n) log2 P(training) before each iteration and after
  // the last (iterations + 1 values); never increases.
  std::vector<double> cross_entropy;
  int iterations = 0;
  bool converged = false;  // stopped because the improvement fell below epsilon
};

class ArcHmm {
 public:
  ArcHmm(int n_states, int n_symbols, int start_state);
  int states() const { return n_; }
  int symbols() const { return m_; }
  int start() const { return start_; }
  double& arc(int from, int to, int symbol) { return p_[(static_cast<size_t>(from) * n_ + to) * m_ + symbol]; }
  double arc(int from, int to, int symbol) const { return p_[(static_cast<size_t>(from) * n_ + to) * m_ + symbol]; }

  struct Forward {
    // alpha_hat[t][i] = α_i(t+1) / P(w_1..t) for t = 0..T (t = 0: before any
    // output; the seed's α_i(1) = 1 for the start state), each row summing to 1;
    // log_prob[t] = ln P(w_1..t), so α_i = alpha_hat · exp(log_prob).
    std::vector<std::vector<double>> alpha_hat;
    std::vector<double> log_prob;
    double alpha(size_t t, int i) const;
  };
  // Throws std::invalid_argument for a symbol out of range.
  Forward forward(const std::vector<int>& w) const;

  struct Viterbi {
    // log_delta[t][i]: ln of the probability of the most likely state
    // sequence ending in i after t outputs (−inf when none); back[t][i] its
    // previous state (-1 at t = 0).
    std::vector<std::vector<double>> log_delta;
    std::vector<std::vector<int>> back;
    // The most likely state sequence (t + 1 states) ending in `state` after t outputs.
    std::vector<int> path(size_t t, int state) const;
  };
  Viterbi viterbi(const std::vector<int>& w) const;

  // Re-estimates the arc probabilities from training sequences (expected arc
  // counts from α and β, Rabiner eq. 40–41 with emissions on arcs); stops
  // when the cross-entropy improves by less than epsilon (bits per symbol).
  BaumWelchResult baum_welch(const std::vector<std::vector<int>>& training, double epsilon, int max_iterations);

 private:
  std::vector<std::vector<double>> backward_hat(const std::vector<int>& w, const Forward& f) const;
  int n_, m_, start_;
  std::vector<double> p_;
};

class PlaceHmm {
 public:
  // trans[j * n + i] = P(L_t = i | L_t−1 = j) (rows sum to 1; the seed's
  // A(i, j)); initial[i] = P(L_1 = i) before the first observation.
  PlaceHmm(int n, std::vector<double> trans, std::vector<double> initial);
  // Stay with probability `stay`, else move to a neighbour (uniformly); a
  // fraction `teleport` of all mass goes uniformly to every place (kidnapping,
  // and a way out of a wrong hypothesis). Uniform initial distribution.
  static PlaceHmm from_graph(const std::vector<std::vector<int>>& neighbours, double stay, double teleport);

  int places() const { return n_; }
  double trans(int from, int to) const { return a_[static_cast<size_t>(from) * n_ + to]; }
  const std::vector<double>& initial() const { return pi_; }

  // Forward filtering: post[t][i] = P(L_t = i | o_1..t). *log_likelihood =
  // ln P(o_1..T) (up to the per-frame factors of lik). Throws
  // std::invalid_argument for a row of the wrong size, a negative or
  // non-finite value, or a frame no place can explain (all zero).
  Likelihoods filter(const Likelihoods& lik, double* log_likelihood = nullptr) const;
  // The most likely place sequence (log space; ties to the lowest index).
  std::vector<int> viterbi(const Likelihoods& lik) const;
  // Learns the transitions (and initial distribution) from unlabelled
  // sequences; emissions stay as given. Zero transitions stay zero.
  // prior_weight > 0 adds prior_weight x the starting transitions to each
  // row's expected counts (a Dirichlet prior, MAP estimate) so that short
  // training routes do not erase transitions they never show; the
  // likelihood is then no longer guaranteed to rise at every step.
  BaumWelchResult baum_welch(const std::vector<Likelihoods>& training, double epsilon, int max_iterations,
                             double prior_weight = 0);

 private:
  void check(const Likelihoods& lik) const;
  int n_;
  std::vector<double> a_, pi_;
};

}  // namespace fb
