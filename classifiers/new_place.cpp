#include "classifiers/new_place.hpp"

#include <stdexcept>
#include <string>

#include "classifiers/place_recognition.hpp"
#include "harness/core/errors.hpp"

namespace fb {

PlaceHmm with_new_place(const PlaceHmm& known, double enter, double stay_new) {
  const int n = known.places(), m = n + 1;  // state n: the new place
  std::vector<double> trans(static_cast<size_t>(m) * m, 0.0), initial(m, 0.0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) trans[static_cast<size_t>(j) * m + i] = (1 - enter) * known.trans(j, i);
    trans[static_cast<size_t>(j) * m + n] = enter;
  }
  for (int i = 0; i < n; ++i) trans[static_cast<size_t>(n) * m + i] = (1 - stay_new) / n;
  trans[static_cast<size_t>(n) * m + n] = stay_new;
  for (int i = 0; i < n; ++i) initial[i] = (1 - enter) * known.initial()[i];
  initial[n] = enter;
  return PlaceHmm(m, trans, initial);
}

std::vector<double> with_mean_field_place(std::vector<double> counts, double margin) {
  double mean = 0;
  for (double v : counts) mean += v;
  if (!counts.empty()) mean /= static_cast<double>(counts.size());
  counts.push_back(mean + margin);  // the mean-field place, plus the margin
  return counts;
}

std::vector<double> with_sampled_place(const std::vector<double>& counts, int n, double margin) {
  if (n < 0 || static_cast<int>(counts.size()) <= n)
    precondition_failed("sampled new place: " + std::to_string(counts.size()) + " scores for " + std::to_string(n) +
                        " mapped places and at least one outside place");
  std::vector<double> out(counts.begin(), counts.begin() + n);
  double mean = 0;
  for (size_t k = n; k < counts.size(); ++k) mean += counts[k];
  mean /= static_cast<double>(counts.size() - n);
  out.push_back(mean + margin);  // the average of the sampled places, plus the margin
  return out;
}

NewPlaceResult filter_new_place(const std::vector<std::vector<int>>& neighbours,
                                const std::vector<std::vector<double>>& scores, const NewPlaceOptions& o) {
  auto in01 = [](double v, const char* name) {
    if (!(v > 0 && v < 1)) throw std::invalid_argument(std::string("new place: ") + name + " must lie in (0, 1)");
  };
  in01(o.enter, "enter");
  in01(o.stay_new, "stay_new");
  in01(o.threshold, "threshold");
  if (!(o.prior > 0)) throw std::invalid_argument("new place: prior must be > 0");
  const int n = static_cast<int>(neighbours.size());
  if (n == 0) throw std::invalid_argument("new place: the map has no place");
  const PlaceHmm hmm = with_new_place(PlaceHmm::from_graph(neighbours, o.stay, o.teleport), o.enter, o.stay_new);
  Likelihoods lik;
  lik.reserve(scores.size());
  for (size_t t = 0; t < scores.size(); ++t) {
    if (static_cast<int>(scores[t].size()) != n)
      throw std::invalid_argument("new place: frame " + std::to_string(t) + " has " + std::to_string(scores[t].size()) +
                                  " scores, the map " + std::to_string(n) + " places");
    lik.push_back(vote_likelihood(with_mean_field_place(scores[t], o.margin), o.prior));
  }
  const Likelihoods post = hmm.filter(lik);
  NewPlaceResult r;
  for (const auto& p : post) {
    r.p_new.push_back(p[n]);
    if (p[n] >= o.threshold) {
      r.place.push_back(-1);
    } else {
      std::vector<double> k(p.begin(), p.begin() + n);
      r.place.push_back(argmax(k));
    }
  }
  return r;
}

}  // namespace fb
