// The translation unit with CGAL's alpha-expansion (Boykov, Veksler, Zabih,
// PAMI 2001): CGAL::alpha_expansion_graphcut over an edge list, with its
// Boost-based max-flow (Boykov-Kolmogorov) on an adjacency list or a
// compressed sparse row graph.
// Boost's Boykov-Kolmogorov max-flow trips GCC 12's -Wmaybe-uninitialized
// when inlined here (a false positive inside boost/property_map).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/boost/graph/alpha_expansion_graphcut.h>

#include "classifiers/scan_classifier.hpp"

namespace fb {

double alpha_expansion(const Edges& edges, const std::vector<double>& w, const std::vector<std::vector<double>>& cost,
                       std::vector<std::size_t>& labels, MaxFlowGraph impl) {
  if (labels.empty() || cost.empty()) return 0;
  if (impl == MaxFlowGraph::CompressedSparseRow)
    return CGAL::alpha_expansion_graphcut(edges, w, cost, labels, CGAL::Alpha_expansion_boost_compressed_sparse_row_tag());
  return CGAL::alpha_expansion_graphcut(edges, w, cost, labels, CGAL::Alpha_expansion_boost_adjacency_list_tag());
}
#pragma GCC diagnostic pop

}  // namespace fb
