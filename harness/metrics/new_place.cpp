#include "harness/metrics/new_place.hpp"

#include <limits>
#include <stdexcept>

namespace fb {

NewPlaceScore new_place_score(const std::vector<char>& truth_new, const std::vector<double>& p_new, double threshold) {
  if (truth_new.size() != p_new.size()) throw std::invalid_argument("new_place_score: sizes differ");
  std::vector<char> decided(p_new.size());
  for (size_t t = 0; t < p_new.size(); ++t) decided[t] = p_new[t] >= threshold;
  NewPlaceScore s = new_place_decisions(truth_new, decided);
  s.pr = loop_closure_pr(p_new, truth_new, truth_new);
  return s;
}

NewPlaceScore new_place_decisions(const std::vector<char>& truth_new, const std::vector<char>& decided_new) {
  if (truth_new.size() != decided_new.size()) throw std::invalid_argument("new_place_decisions: sizes differ");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  NewPlaceScore s;
  for (size_t t = 0; t < truth_new.size(); ++t) {
    const bool d = decided_new[t] != 0;
    s.new_frames += truth_new[t] ? 1 : 0;
    s.decided_new += d ? 1 : 0;
    s.true_positives += d && truth_new[t] ? 1 : 0;
  }
  s.precision = s.decided_new > 0 ? static_cast<double>(s.true_positives) / s.decided_new : nan;
  s.recall = s.new_frames > 0 ? static_cast<double>(s.true_positives) / s.new_frames : nan;
  s.f1 = s.true_positives > 0 ? 2 * s.precision * s.recall / (s.precision + s.recall) : (s.new_frames > 0 ? 0 : nan);
  return s;
}

NewPlaceVisits new_place_visits(const std::vector<char>& truth_new, const std::vector<char>& decided_new) {
  if (truth_new.size() != decided_new.size()) throw std::invalid_argument("new_place_visits: sizes differ");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  NewPlaceVisits v;
  double delay = 0;
  for (size_t t = 0; t < truth_new.size();) {
    if (!truth_new[t]) {
      ++v.mapped_frames;
      v.false_new += decided_new[t] ? 1 : 0;
      ++t;
      continue;
    }
    size_t end = t;
    while (end < truth_new.size() && truth_new[end]) ++end;
    ++v.visits;
    for (size_t k = t; k < end; ++k)
      if (decided_new[k]) {
        ++v.detected;
        delay += static_cast<double>(k - t);
        break;
      }
    t = end;
  }
  v.mean_delay = v.detected > 0 ? delay / v.detected : nan;
  v.false_new_rate = v.mapped_frames > 0 ? static_cast<double>(v.false_new) / v.mapped_frames : nan;
  return v;
}

}  // namespace fb
