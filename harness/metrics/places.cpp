#include "harness/metrics/places.hpp"

#include <limits>

#include "harness/core/errors.hpp"

namespace fb {

double recognition_rate(const std::vector<int>& truth, const std::vector<int>& label, const std::vector<char>& mask) {
  expects(label.size() == truth.size() && (mask.empty() || mask.size() == truth.size()),
          "recognition_rate: truth, labels and mask differ in length");
  int ok = 0, m = 0;
  for (size_t k = 0; k < truth.size(); ++k) {
    if (!mask.empty() && !mask[k]) continue;
    ++m;
    ok += label[k] == truth[k];
  }
  return m > 0 ? static_cast<double>(ok) / m : std::numeric_limits<double>::quiet_NaN();
}

double error_share(const std::vector<int>& truth, const std::vector<int>& label, const std::vector<char>& mask) {
  expects(label.size() == truth.size() && mask.size() == truth.size(),
          "error_share: truth, labels and mask differ in length");
  int e = 0, b = 0;
  for (size_t k = 0; k < truth.size(); ++k)
    if (label[k] != truth[k]) {
      ++e;
      b += mask[k] != 0;
    }
  return e > 0 ? static_cast<double>(b) / e : std::numeric_limits<double>::quiet_NaN();
}

std::vector<std::vector<int>> place_confusion(int n, const std::vector<int>& truth, const std::vector<int>& label) {
  expects(label.size() == truth.size(), "place_confusion: truth and labels differ in length");
  std::vector<std::vector<int>> m(n, std::vector<int>(n, 0));
  for (size_t t = 0; t < truth.size(); ++t)
    if (truth[t] >= 0 && truth[t] < n && label[t] >= 0 && label[t] < n) ++m[truth[t]][label[t]];
  return m;
}

}  // namespace fb
