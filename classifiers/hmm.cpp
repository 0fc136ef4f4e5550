// Discrete hidden Markov models (see hmm.hpp). Seed: P. Robertson,
// "Introduction to SLAM, Part II" (HMM forward probabilities, Viterbi and
// Baum-Welch on a machine with emissions on arcs; Markov localisation over a
// topological map after J. Kosecka, F. Li, X. Yang, "Global localization and
// relative positioning based on scale-invariant keypoints" / Kosecka et al.,
// "Qualitative image based localization in indoor environments", CVPR 2003).
// Algorithms as L. Rabiner, "A tutorial on hidden Markov models and selected
// applications in speech recognition", Proc. IEEE 77(2), 1989:
//   forward   α_j(t+1) = Σ_i α_i(t) P(s_i -w_t-> s_j)         (arcs)
//             α_i(t)   = P(o_t | i) Σ_j A(i, j) α_j(t−1)        (states)
//   scaling   α̂(t) = α(t) / c_t with c_t = Σ_i of the unscaled step, so
//             ln P(o_1..T) = Σ_t ln c_t (Rabiner §V.A); β̂ uses the same c_t;
//   Viterbi   δ_j(t+1) = max_i δ_i(t) P(...), in log space, back-pointers;
//   Baum-Welch a_ij ← Σ_t ξ_t(i, j) / Σ_t Σ_j ξ_t(i, j) with
//             ξ_t(i, j) = α̂_i(t) a_ij b_j(o_t+1) β̂_j(t+1) / c_t+1.
// The stopping rule is the seed's: iterate while the cross-entropy
// −(1/n) log2 P(w_1..n) improves by at least ε.
// Deviations: PlaceHmm::baum_welch keeps the initial distribution (test routes
// may start anywhere) and learns the transitions only, as the issue asks; it
// can add a Dirichlet prior (pseudo-counts from the graph's transitions) so a
// short training route does not erase the transitions it never shows.
#include "classifiers/hmm.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/registry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fb {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLn2 = 0.69314718055994530942;

double safe_log(double v) { return v > 0 ? std::log(v) : -kInf; }
}  // namespace

// ---------------------------------------------------------------- ArcHmm

ArcHmm::ArcHmm(int n_states, int n_symbols, int start_state) : n_(n_states), m_(n_symbols), start_(start_state) {
  if (n_ < 1 || m_ < 1) precondition_failed("ArcHmm: need at least one state and one symbol");
  if (start_ < 0 || start_ >= n_) precondition_failed("ArcHmm: start state out of range");
  p_.assign(static_cast<size_t>(n_) * n_ * m_, 0.0);
}

double ArcHmm::Forward::alpha(size_t t, int i) const {
  return std::isinf(log_prob[t]) ? 0.0 : alpha_hat[t][i] * std::exp(log_prob[t]);
}

ArcHmm::Forward ArcHmm::forward(const std::vector<int>& w) const {
  Forward f;
  f.alpha_hat.assign(w.size() + 1, std::vector<double>(n_, 0.0));
  f.log_prob.assign(w.size() + 1, -kInf);
  f.alpha_hat[0][start_] = 1.0;
  f.log_prob[0] = 0.0;
  for (size_t t = 0; t < w.size(); ++t) {
    const int k = w[t];
    if (k < 0 || k >= m_)
      precondition_failed("ArcHmm: symbol " + std::to_string(k) + " at position " + std::to_string(t) +
                          " out of range");
    if (std::isinf(f.log_prob[t])) continue;  // an impossible prefix stays impossible
    std::vector<double>& next = f.alpha_hat[t + 1];
    for (int i = 0; i < n_; ++i) {
      const double a = f.alpha_hat[t][i];
      if (a == 0) continue;
      for (int j = 0; j < n_; ++j) next[j] += a * arc(i, j, k);
    }
    double c = 0;
    for (double v : next) c += v;
    if (c <= 0) {
      std::fill(next.begin(), next.end(), 0.0);
      continue;
    }
    for (double& v : next) v /= c;
    f.log_prob[t + 1] = f.log_prob[t] + std::log(c);
  }
  return f;
}

std::vector<std::vector<double>> ArcHmm::backward_hat(const std::vector<int>& w, const Forward& f) const {
  const size_t T = w.size();
  std::vector<std::vector<double>> b(T + 1, std::vector<double>(n_, 0.0));
  std::fill(b[T].begin(), b[T].end(), 1.0);
  for (size_t t = T; t-- > 0;) {
    const double c = std::exp(f.log_prob[t + 1] - f.log_prob[t]);
    for (int i = 0; i < n_; ++i) {
      double s = 0;
      for (int j = 0; j < n_; ++j) s += arc(i, j, w[t]) * b[t + 1][j];
      b[t][i] = s / c;
    }
  }
  return b;
}

std::vector<int> ArcHmm::Viterbi::path(size_t t, int state) const {
  std::vector<int> p(t + 1);
  p[t] = state;
  for (size_t s = t; s > 0; --s) p[s - 1] = back[s][p[s]];
  return p;
}

ArcHmm::Viterbi ArcHmm::viterbi(const std::vector<int>& w) const {
  Viterbi v;
  v.log_delta.assign(w.size() + 1, std::vector<double>(n_, -kInf));
  v.back.assign(w.size() + 1, std::vector<int>(n_, -1));
  v.log_delta[0][start_] = 0.0;
  for (size_t t = 0; t < w.size(); ++t) {
    const int k = w[t];
    if (k < 0 || k >= m_)
      precondition_failed("ArcHmm: symbol " + std::to_string(k) + " at position " + std::to_string(t) +
                          " out of range");
    for (int j = 0; j < n_; ++j) {
      double best = -kInf;
      int arg = -1;
      for (int i = 0; i < n_; ++i) {
        const double s = v.log_delta[t][i] + safe_log(arc(i, j, k));
        if (s > best) {
          best = s;
          arg = i;
        }
      }
      v.log_delta[t + 1][j] = best;
      v.back[t + 1][j] = arg;
    }
  }
  return v;
}

BaumWelchResult ArcHmm::baum_welch(const std::vector<std::vector<int>>& training, double epsilon, int max_iterations) {
  if (training.empty()) precondition_failed("ArcHmm::baum_welch: no training sequence");
  size_t n_symbols = 0;
  for (const auto& w : training) n_symbols += w.size();
  if (n_symbols == 0) precondition_failed("ArcHmm::baum_welch: training sequences are empty");
  auto cross_entropy = [&](std::vector<Forward>* fs) {
    double lp = 0;
    for (size_t s = 0; s < training.size(); ++s) {
      Forward f = forward(training[s]);
      if (std::isinf(f.log_prob.back()))
        precondition_failed("ArcHmm::baum_welch: training sequence " + std::to_string(s) +
                            " has probability 0 under the model");
      lp += f.log_prob.back();
      if (fs) fs->push_back(std::move(f));
    }
    return -lp / kLn2 / static_cast<double>(n_symbols);
  };
  BaumWelchResult res;
  std::vector<Forward> fs;
  res.cross_entropy.push_back(cross_entropy(&fs));
  for (int it = 0; it < max_iterations; ++it) {
    std::vector<double> count(p_.size(), 0.0);
    for (size_t s = 0; s < training.size(); ++s) {
      const auto& w = training[s];
      const Forward& f = fs[s];
      const auto b = backward_hat(w, f);
      for (size_t t = 0; t < w.size(); ++t) {
        const double c = std::exp(f.log_prob[t + 1] - f.log_prob[t]);
        for (int i = 0; i < n_; ++i)
          for (int j = 0; j < n_; ++j)
            count[(static_cast<size_t>(i) * n_ + j) * m_ + w[t]] +=
                f.alpha_hat[t][i] * arc(i, j, w[t]) * b[t + 1][j] / c;
      }
    }
    for (int i = 0; i < n_; ++i) {
      const size_t row = static_cast<size_t>(i) * n_ * m_;
      double total = 0;
      for (size_t q = 0; q < static_cast<size_t>(n_) * m_; ++q) total += count[row + q];
      if (total <= 0) continue;  // state never visited: keep its arcs
      for (size_t q = 0; q < static_cast<size_t>(n_) * m_; ++q) p_[row + q] = count[row + q] / total;
    }
    fs.clear();
    res.cross_entropy.push_back(cross_entropy(&fs));
    res.iterations = it + 1;
    const double gain = res.cross_entropy[res.cross_entropy.size() - 2] - res.cross_entropy.back();
    if (gain < epsilon) {
      res.converged = true;
      break;
    }
  }
  return res;
}

// ---------------------------------------------------------------- PlaceHmm

PlaceHmm::PlaceHmm(int n, std::vector<double> transitions, std::vector<double> initial)
    : n_(n), a_(std::move(transitions)), pi_(std::move(initial)) {
  if (n_ < 1) precondition_failed("PlaceHmm: need at least one place");
  if (a_.size() != static_cast<size_t>(n_) * n_ || pi_.size() != static_cast<size_t>(n_))
    precondition_failed("PlaceHmm: transition matrix or initial distribution of the wrong size");
  for (int j = 0; j < n_; ++j) {
    double s = 0;
    for (int i = 0; i < n_; ++i) {
      if (!(trans(j, i) >= 0)) precondition_failed("PlaceHmm: negative transition probability");
      s += trans(j, i);
    }
    if (std::fabs(s - 1) > 1e-6)
      precondition_failed("PlaceHmm: transitions from place " + std::to_string(j) + " sum to " + std::to_string(s) +
                          ", not 1");
  }
}

PlaceHmm PlaceHmm::from_graph(const std::vector<std::vector<int>>& nb, double stay, double teleport) {
  const int n = static_cast<int>(nb.size());
  if (n < 1) precondition_failed("PlaceHmm::from_graph: empty graph");
  if (!(stay >= 0 && stay <= 1) || !(teleport >= 0 && teleport <= 1))
    precondition_failed("PlaceHmm::from_graph: stay and teleport must lie in [0, 1]");
  std::vector<double> a(static_cast<size_t>(n) * n, 0.0);
  for (int j = 0; j < n; ++j) {
    double* row = &a[static_cast<size_t>(j) * n];
    std::vector<int> out;
    for (int i : nb[j])
      if (i != j && i >= 0 && i < n && std::find(out.begin(), out.end(), i) == out.end()) out.push_back(i);
    row[j] += out.empty() ? 1.0 : stay;
    for (int i : out) row[i] += (1 - stay) / out.size();
    for (int i = 0; i < n; ++i) row[i] = (1 - teleport) * row[i] + teleport / n;
  }
  return PlaceHmm(n, std::move(a), std::vector<double>(n, 1.0 / n));
}

void PlaceHmm::check(const Likelihoods& lik) const {
  for (size_t t = 0; t < lik.size(); ++t) {
    if (lik[t].size() != static_cast<size_t>(n_))
      precondition_failed("frame " + std::to_string(t) + ": " + std::to_string(lik[t].size()) + " likelihoods for " +
                          std::to_string(n_) + " places");
    for (double v : lik[t])
      if (!(v >= 0) || !std::isfinite(v))
        precondition_failed("frame " + std::to_string(t) + ": likelihood " + std::to_string(v) +
                            " is not a finite non-negative number");
  }
}

Likelihoods PlaceHmm::filter(const Likelihoods& lik, double* log_likelihood) const {
  check(lik);
  Likelihoods post(lik.size(), std::vector<double>(n_, 0.0));
  double lp = 0;
  std::vector<double> pred(n_);
  for (size_t t = 0; t < lik.size(); ++t) {
    if (t == 0) {
      pred = pi_;
    } else {
      std::fill(pred.begin(), pred.end(), 0.0);
      for (int j = 0; j < n_; ++j) {
        const double pj = post[t - 1][j];
        if (pj == 0) continue;
        const double* row = &a_[static_cast<size_t>(j) * n_];
        for (int i = 0; i < n_; ++i) pred[i] += row[i] * pj;
      }
    }
    double c = 0;
    for (int i = 0; i < n_; ++i) c += (post[t][i] = lik[t][i] * pred[i]);
    if (!(c > 0)) precondition_failed("frame " + std::to_string(t) + ": no reachable place explains it");
    for (double& v : post[t]) v /= c;
    lp += std::log(c);
  }
  if (log_likelihood) *log_likelihood = lp;
  return post;
}

std::vector<int> PlaceHmm::viterbi(const Likelihoods& lik) const {
  check(lik);
  const size_t T = lik.size();
  std::vector<int> path(T, 0);
  if (T == 0) return path;
  std::vector<double> la(a_.size());
  for (size_t q = 0; q < a_.size(); ++q) la[q] = safe_log(a_[q]);
  std::vector<std::vector<int>> back(T, std::vector<int>(n_, -1));
  std::vector<double> d(n_), nd(n_);
  for (int i = 0; i < n_; ++i) d[i] = safe_log(pi_[i]) + safe_log(lik[0][i]);
  for (size_t t = 1; t < T; ++t) {
    for (int i = 0; i < n_; ++i) {
      double best = -kInf;
      int arg = -1;
      for (int j = 0; j < n_; ++j) {
        const double s = d[j] + la[static_cast<size_t>(j) * n_ + i];
        if (s > best) {
          best = s;
          arg = j;
        }
      }
      nd[i] = best + safe_log(lik[t][i]);
      back[t][i] = arg;
    }
    d.swap(nd);
  }
  int arg = 0;
  for (int i = 1; i < n_; ++i)
    if (d[i] > d[arg]) arg = i;
  if (std::isinf(d[arg])) precondition_failed("Viterbi: no place sequence explains the frames");
  path[T - 1] = arg;
  for (size_t t = T - 1; t > 0; --t) path[t - 1] = back[t][path[t]];
  return path;
}

BaumWelchResult PlaceHmm::baum_welch(const std::vector<Likelihoods>& training, double epsilon, int max_iterations,
                                     double prior_weight) {
  const std::vector<double> prior = a_;
  size_t frames = 0;
  for (const auto& s : training) frames += s.size();
  if (frames == 0) precondition_failed("PlaceHmm::baum_welch: no training frame");
  BaumWelchResult res;
  auto pass = [&](std::vector<double>* count) {
    double lp = 0;
    for (const Likelihoods& lik : training) {
      if (lik.empty()) continue;
      double l = 0;
      const Likelihoods ah = filter(lik, &l);
      lp += l;
      if (!count) continue;
      const size_t T = lik.size();
      // c_t recomputed from α̂(t−1): c_t = Σ_i lik_t(i) Σ_j α̂_j(t−1) a_ji.
      std::vector<double> c(T, 0.0);
      for (size_t t = 1; t < T; ++t)
        for (int i = 0; i < n_; ++i) {
          double p = 0;
          for (int j = 0; j < n_; ++j) p += ah[t - 1][j] * trans(j, i);
          c[t] += lik[t][i] * p;
        }
      std::vector<double> b(n_, 1.0), nb(n_);
      for (size_t t = T - 1; t > 0; --t) {
        // ξ_{t−1}(j, i) = α̂_j(t−1) a_ji lik_t(i) β̂_i(t) / c_t
        for (int j = 0; j < n_; ++j) {
          const double aj = ah[t - 1][j];
          if (aj == 0) continue;
          for (int i = 0; i < n_; ++i)
            (*count)[static_cast<size_t>(j) * n_ + i] += aj * trans(j, i) * lik[t][i] * b[i] / c[t];
        }
        for (int j = 0; j < n_; ++j) {
          double s = 0;
          for (int i = 0; i < n_; ++i) s += trans(j, i) * lik[t][i] * b[i];
          nb[j] = s / c[t];
        }
        b.swap(nb);
      }
    }
    return -lp / kLn2 / static_cast<double>(frames);
  };
  res.cross_entropy.push_back(pass(nullptr));
  for (int it = 0; it < max_iterations; ++it) {
    std::vector<double> count(a_.size(), 0.0);
    for (size_t q = 0; q < a_.size(); ++q) count[q] = prior_weight * prior[q];
    pass(&count);
    for (int j = 0; j < n_; ++j) {
      double total = 0;
      for (int i = 0; i < n_; ++i) total += count[static_cast<size_t>(j) * n_ + i];
      if (total <= 0) continue;  // never left: keep the prior row
      for (int i = 0; i < n_; ++i) a_[static_cast<size_t>(j) * n_ + i] = count[static_cast<size_t>(j) * n_ + i] / total;
    }
    res.cross_entropy.push_back(pass(nullptr));
    res.iterations = it + 1;
    if (res.cross_entropy[res.cross_entropy.size() - 2] - res.cross_entropy.back() < epsilon) {
      res.converged = true;
      break;
    }
  }
  return res;
}

}  // namespace fb

// ---------------------------------------------------------------- the "hmm" classifier

#include "classifiers/new_place.hpp"
#include "classifiers/place_recognition.hpp"
#include "harness/core/options.hpp"

namespace fb {
namespace {

struct HmmOptions {
  double stay = 0.8;
  double teleport = 0.01;
  double count_prior = 1.0;
  double exponent = 1.0;
  bool learn = false;  // baum_welch
  double epsilon = 1e-4;
  int max_iterations = 20;
  double prior_weight = 20.0;
  // FAB-MAP's new-place state (classifiers/new_place.hpp).
  bool new_place = false;
  double enter = 0.05, stay_new = 0.7, margin = 2.0, threshold = 0.5;
  enum class NewLikelihood { MeanField, Sampled };
  NewLikelihood likelihood = NewLikelihood::MeanField;
  int samples = 8;  // sampled: outside places averaged
};

// The options that only apply with new_place true.
const char* const kNewPlaceKeys[] = {"new_place_enter",     "new_place_stay",       "new_place_margin",
                                     "new_place_threshold", "new_place_likelihood", "new_place_samples"};

const ParamBinding<HmmOptions>& hmm_params() {
  using O = HmmOptions;
  static const auto b =
      ParamBinding<O>()
          .number("stay", &O::stay, 0.0, 1.0, "P(staying at a place) between frames; the rest goes to its neighbours")
          .number("teleport", &O::teleport, 0.0, 1.0, "mass spread uniformly over all places each step (kidnapping)")
          .number("count_prior", &O::count_prior, 0.0, 1e6,
                  "P(o|i) = (C(i) + count_prior) / sum_j (C(j) + count_prior)")
          .number("exponent", &O::exponent, 0.1, 20.0,
                  "P(o|i) proportional to the normalised count to this power (1: the seed's C(i) / sum_j C(j))")
          .flag("baum_welch", &O::learn, "learn the transitions from the dataset's training routes")
          .number("epsilon", &O::epsilon, 0.0, 10.0,
                  "Baum-Welch stops when the cross-entropy improves less (bits/frame)")
          .integer("max_iterations", &O::max_iterations, 1, 10000, "Baum-Welch iteration cap")
          .number("prior_weight", &O::prior_weight, 0.0, 1e9,
                  "Baum-Welch: pseudo-frames of the graph's transitions added to each place's counts (0: plain ML)")
          .flag("new_place", &O::new_place,
                "add FAB-MAP's new-place state: frames of places not in the map are labelled new (mean-field "
                "likelihood)")
          .number("new_place_enter", &O::enter, 0.0, 1.0,
                  "new_place: prior P(mapped -> new) per frame, in (0, 1) (FAB-MAP's new-place prior)")
          .number("new_place_stay", &O::stay_new, 0.0, 1.0,
                  "new_place: P(new -> new) per frame, in (0, 1); the rest returns uniformly to the mapped places")
          .number("new_place_margin", &O::margin, 0.0, 1e6,
                  "new_place: the new place's vote count is the mean of the frame's counts plus this")
          .number("new_place_threshold", &O::threshold, 0.0, 1.0,
                  "new_place: decide new when P(new | o_1..t) >= this, in (0, 1)")
          .choice("new_place_likelihood", &O::likelihood,
                  EnumTable<O::NewLikelihood>{{"mean-field", O::NewLikelihood::MeanField},
                                              {"sampled", O::NewLikelihood::Sampled}},
                  "new_place: P(o | new) from the mean-field place (mean of the mapped counts) or sampled (FAB-MAP "
                  "IJRR 2008 IV-C: mean count of training places outside the map, the dataset's outside_places)")
          .integer("new_place_samples", &O::samples, 1, 1000,
                   "new_place_likelihood sampled: how many of the dataset's outside places are averaged (the "
                   "first ones)");
  return b;
}

// P(o | i) = ((C(i) + prior) / Σ_j (C(j) + prior))^exponent, renormalised;
// exponent 1 is the seed's likelihood.
Likelihoods likelihoods(const PlaceScores& s, double prior, double exponent) {
  Likelihoods l;
  l.reserve(s.size());
  for (const auto& c : s) {
    std::vector<double> p = vote_likelihood(c, prior);
    if (exponent != 1) {
      double sum = 0;
      for (double& v : p) sum += (v = std::pow(v, exponent));
      if (sum > 0)
        for (double& v : p) v /= sum;
    }
    l.push_back(std::move(p));
  }
  return l;
}

bool sampled(const HmmOptions& o) { return o.new_place && o.likelihood == HmmOptions::NewLikelihood::Sampled; }

// With the new-place state: the new place's count appended to the n mapped
// places' (mean-field: from the n counts; sampled: each row holds n + samples
// counts, the last ones of outside places, averaged).
PlaceScores observed(const PlaceScores& s, const HmmOptions& o, int n) {
  if (!o.new_place) return s;
  PlaceScores e;
  e.reserve(s.size());
  for (size_t t = 0; t < s.size(); ++t) {
    const auto& c = s[t];
    const size_t want = static_cast<size_t>(n) + (sampled(o) ? o.samples : 0);
    if (c.size() != want)
      precondition_failed("hmm: frame " + std::to_string(t) + " has " + std::to_string(c.size()) + " scores, not " +
                          std::to_string(want) + (sampled(o) ? " (mapped places, then sampled outside places)" : ""));
    e.push_back(sampled(o) ? with_sampled_place(c, n, o.margin) : with_mean_field_place(c, o.margin));
  }
  return e;
}

class HmmModel final : public SequenceModel {
 public:
  // h: over the map's n places, or n + 1 states when o.new_place (state n: new).
  HmmModel(PlaceHmm h, const HmmOptions& o, int iterations) : h_(std::move(h)), o_(o), iterations_(iterations) {}
  std::vector<int> filter(const PlaceScores& s) const override {
    const Likelihoods post = posterior(s);
    const int n = mapped();
    std::vector<int> out;
    out.reserve(post.size());
    for (const auto& p : post) {
      if (o_.new_place && p[n] >= o_.threshold) {
        out.push_back(-1);
      } else {
        out.push_back(argmax(std::vector<double>(p.begin(), p.begin() + n)));
      }
    }
    return out;
  }
  std::vector<int> smooth(const PlaceScores& s) const override {
    std::vector<int> path = h_.viterbi(likelihoods(observed(s, o_, mapped()), o_.count_prior, o_.exponent));
    for (int& l : path)
      if (l == mapped()) l = -1;  // the new place
    return path;
  }
  int training_iterations() const override { return iterations_; }
  bool has_new_place() const override { return o_.new_place; }
  std::vector<double> new_place_probability(const PlaceScores& s) const override {
    if (!o_.new_place) return {};
    std::vector<double> p;
    for (const auto& row : posterior(s)) p.push_back(row[mapped()]);
    return p;
  }

 private:
  int mapped() const { return o_.new_place ? h_.places() - 1 : h_.places(); }
  Likelihoods posterior(const PlaceScores& s) const {
    return h_.filter(likelihoods(observed(s, o_, mapped()), o_.count_prior, o_.exponent));
  }
  PlaceHmm h_;
  HmmOptions o_;
  int iterations_;
};

class HmmFilter final : public SequenceFilter {
 public:
  explicit HmmFilter(HmmOptions o) : o_(o) {}
  std::unique_ptr<SequenceModel> fit(const PlaceGraph& g, const std::vector<PlaceScores>& training) const override {
    PlaceHmm h = PlaceHmm::from_graph(g.neighbours, o_.stay, o_.teleport);
    if (o_.new_place) h = with_new_place(h, o_.enter, o_.stay_new);
    int it = 0;
    if (o_.learn && !training.empty()) {
      // With the new-place state, Baum-Welch learns its transitions too.
      std::vector<Likelihoods> tl;
      for (const auto& s : training) tl.push_back(likelihoods(observed(s, o_, g.size()), o_.count_prior, o_.exponent));
      it = h.baum_welch(tl, o_.epsilon, o_.max_iterations, o_.prior_weight).iterations;
    }
    return std::make_unique<HmmModel>(std::move(h), o_, it);
  }
  int sampled_places() const override { return sampled(o_) ? o_.samples : 0; }

 private:
  HmmOptions o_;
};

}  // namespace

void register_hmm(Registry& r) {
  ComponentInfo i;
  i.name = "hmm";
  i.doc = "discrete HMM over the place graph: forward filtering, Viterbi smoothing, optional Baum-Welch (Rabiner 1989)";
  i.origin = "native";
  i.extra["role"] = kRoleSequenceFilter;
  i.params = hmm_params().schema();
  i.check = [](const ParamSet& p, const std::string& path) {
    if (!p.get_bool("baum_welch"))
      for (const char* k : {"epsilon", "max_iterations", "prior_weight"})
        if (p.given(k)) throw InputError(path + "." + k, std::string("'") + k + "' only applies with baum_welch true");
    if (!p.get_bool("new_place")) {
      for (const char* k : kNewPlaceKeys)
        if (p.given(k)) throw InputError(path + "." + k, std::string("'") + k + "' only applies with new_place true");
    } else {
      if (p.given("new_place_samples") && p.get_string("new_place_likelihood") != "sampled")
        throw InputError(path + ".new_place_samples",
                         "'new_place_samples' only applies with new_place_likelihood \"sampled\"");
      for (const char* k : {"new_place_enter", "new_place_stay", "new_place_threshold"})
        if (!(p.get_double(k) > 0 && p.get_double(k) < 1))
          throw InputError(path + "." + k, std::string("'") + k + "' must lie strictly between 0 and 1, not " +
                                               json(p.get_double(k)).dump());
    }
    if (p.get_double("teleport") == 0 && p.get_double("count_prior") == 0)
      throw InputError(path + ".count_prior",
                       "count_prior 0 with teleport 0: a frame that matches no reachable place has probability 0");
  };
  r.add<SequenceFilter>(i, [](const ParamSet& p) { return std::make_unique<HmmFilter>(hmm_params().decode(p)); });
}

}  // namespace fb
