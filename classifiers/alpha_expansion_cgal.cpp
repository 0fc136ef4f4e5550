// The translation unit with CGAL's alpha-expansion (Boykov, Veksler, Zabih,
// PAMI 2001): CGAL::alpha_expansion_graphcut over an edge list, with its
// Boost-based max-flow (Boykov-Kolmogorov) on an adjacency list or a
// compressed sparse row graph.
// Boost's Boykov-Kolmogorov max-flow trips GCC 12's -Wmaybe-uninitialized
// when inlined here (a false positive inside boost/property_map).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/boost/graph/alpha_expansion_graphcut.h>

#include <cmath>

#include "classifiers/scan_classifier.hpp"

namespace fb {

namespace {

// CGAL's solver on costs as given, rounded first when resolution > 0.
double cgal_expansion(const Edges& edges, const std::vector<double>& w, const std::vector<std::vector<double>>& cost,
                      std::vector<std::size_t>& labels, MaxFlowGraph impl, double resolution) {
  if (resolution > 0) {
    // Integer-valued doubles: every sum Boost's max-flow forms is exact.
    std::vector<double> qw(w.size());
    for (size_t k = 0; k < w.size(); ++k) qw[k] = std::round(w[k] / resolution);
    std::vector<std::vector<double>> qc = cost;
    for (auto& c : qc)
      for (double& v : c) v = std::round(v / resolution);
    return resolution * cgal_expansion(edges, qw, qc, labels, impl, 0);
  }
  if (impl == MaxFlowGraph::CompressedSparseRow)
    return CGAL::alpha_expansion_graphcut(edges, w, cost, labels,
                                          CGAL::Alpha_expansion_boost_compressed_sparse_row_tag());
  return CGAL::alpha_expansion_graphcut(edges, w, cost, labels, CGAL::Alpha_expansion_boost_adjacency_list_tag());
}

}  // namespace

// CGAL 5.5's loop (alpha_expansion_graphcut.h) keeps a move while
// `min_cut - flow > flow * tolerance` (tolerance 1e-10), the flow being the
// energy of the move's labelling. When that energy is negative the right side
// is negative, and a move that changes nothing passes whenever rounding makes
// the flow differ from min_cut in the last bits (measured: flows jittering by
// 1e-12 around -541.07 on a small MMM scene, forever), or even when they are
// equal. Shifting each vertex's costs to a minimum of 0 makes every energy
// non-negative; that is what stops the stalls of issue 6.
double alpha_expansion(const Edges& edges, const std::vector<double>& w, const std::vector<std::vector<double>>& cost,
                       std::vector<std::size_t>& labels, MaxFlowGraph impl, double resolution) {
  if (labels.empty() || cost.empty()) return 0;
  double constant = 0;
  const std::vector<std::vector<double>> shifted = shift_costs_non_negative(cost, &constant);
  return constant + cgal_expansion(edges, w, shifted, labels, impl, resolution);
}
#pragma GCC diagnostic pop

}  // namespace fb
