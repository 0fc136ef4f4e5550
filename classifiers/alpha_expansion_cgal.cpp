// The translation unit with CGAL's alpha-expansion (Boykov, Veksler, Zabih,
// PAMI 2001): CGAL::alpha_expansion_graphcut over an edge list, with its
// default max-flow (Boost's Boykov-Kolmogorov on an adjacency list).
// Boost's Boykov-Kolmogorov max-flow trips GCC 12's -Wmaybe-uninitialized
// when inlined here (a false positive inside boost/property_map).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/boost/graph/alpha_expansion_graphcut.h>

#include "classifiers/scan_classifier.hpp"

namespace fb {

double alpha_expansion(const Edges& edges, const std::vector<double>& w, const std::vector<std::vector<double>>& cost,
                       std::vector<std::size_t>& labels) {
  if (labels.empty() || cost.empty()) return 0;
  return CGAL::alpha_expansion_graphcut(edges, w, cost, labels);
}
#pragma GCC diagnostic pop

}  // namespace fb
