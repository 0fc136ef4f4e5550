// Alpha-expansion (Boykov, Veksler, Zabih, PAMI 2001) for Potts energies,
// with the Boykov-Kolmogorov max-flow of Debian's libmaxflow-dev (Kolmogorov's
// maxflow 3.0, PAMI 2004), on integer capacities.
//
// Why integers: the expansion move's min cut is computed exactly, so the
// move never raises the energy and the loop stops after a cycle without a
// strict decrease. With floating-point capacities a max-flow can leave
// residuals of 1e-17 and keep finding paths of that capacity (CGAL's
// Boost-based solver with double costs and DBL_MAX "infinite" edges stalled
// for minutes on some scenes; issue 6). Costs are rounded to multiples of
// `resolution`; the energies reported are those of the unrounded costs.
//
// The move graph (Kolmogorov & Zabih, PAMI 2004, "What energy functions can
// be minimized via graph cuts?"): one binary variable per vertex whose label
// is not alpha (x = 1: take alpha; x = 1 <=> sink side). Vertices already at
// alpha are fixed and fold into their neighbours' unary terms, so the graph
// shrinks as alpha spreads. For an edge (p, q) of weight w, both not alpha:
//   l_p == l_q: E = w [x_p != x_q]            -> arcs p<->q of capacity w;
//   l_p != l_q: E(0,0) = E(0,1) = E(1,0) = w, E(1,1) = 0
//              = w [x_q = 0] + w [x_p = 0, x_q = 1] -> unary w on q's x = 0,
//                                                       arc p->q of capacity w.
// An edge with p at alpha and q not: w on q's x = 0.
#define MAXFLOW_INCLUDE_TEMPLATE_IMPLEMENTATION
#include <maxflow.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "classifiers/scan_classifier.hpp"
#include "harness/core/errors.hpp"

namespace fb {

namespace {

using Cap = long long;
// Capacities as int where every terminal capacity fits (measured ~17% faster
// than long long on a 100k grid: smaller nodes), else long long; flows sum
// in long long either way.

void maxflow_error(const char* msg) { throw std::runtime_error(std::string("maxflow: ") + msg); }

Cap quantise(double v, double resolution, const char* what) {
  if (!std::isfinite(v) || v < 0)
    precondition_failed(std::string("alpha-expansion: ") + what + " is negative or not finite");
  const double q = std::round(v / resolution);
  // Room for sums over millions of vertices.
  if (q > 1e12) precondition_failed(std::string("alpha-expansion: ") + what + " too large for the resolution");
  return static_cast<Cap>(q);
}

// The expansion loop on capacities of type C.
template <class C>
void expand(const Edges& edges, const std::vector<double>& w, const std::vector<std::vector<double>>& cost,
            const std::vector<std::vector<Cap>>& qc, const std::vector<Cap>& qw, std::vector<std::size_t>& labels,
            const ExpansionOptions& opt, ExpansionStats& st) {
  using G = maxflow::Graph<C, C, Cap>;
  const size_t L = qc.size(), n = labels.size();
  auto int_energy = [&](const std::vector<std::size_t>& lab) {
    Cap e = 0;
    for (size_t i = 0; i < n; ++i) e += qc[lab[i]][i];
    for (size_t k = 0; k < edges.size(); ++k)
      if (lab[edges[k].first] != lab[edges[k].second]) e += qw[k];
    return e;
  };
  Cap current = int_energy(labels);
  G g(static_cast<int>(n), static_cast<int>(edges.size()), maxflow_error);
  std::vector<int> node(n, -1);
  std::vector<Cap> cost0(n);  // cost of x = 0 (keep the label), unary part
  std::vector<std::size_t> proposal(n);
  while (st.cycles < opt.max_cycles) {
    bool improved = false;
    for (size_t alpha = 0; alpha < L; ++alpha) {
      g.reset();
      int nodes = 0;
      for (size_t i = 0; i < n; ++i) {
        if (labels[i] == alpha) {
          node[i] = -1;
          continue;
        }
        node[i] = nodes++;
        cost0[i] = qc[labels[i]][i];
      }
      if (nodes == 0) continue;
      g.add_node(nodes);
      for (size_t k = 0; k < edges.size(); ++k) {
        const size_t p = edges[k].first, q = edges[k].second;
        const int np = node[p], nq = node[q];
        if (np < 0 && nq < 0) continue;
        if (np < 0) {
          cost0[q] += qw[k];
        } else if (nq < 0) {
          cost0[p] += qw[k];
        } else if (labels[p] == labels[q]) {
          g.add_edge(np, nq, static_cast<C>(qw[k]), static_cast<C>(qw[k]));
        } else {
          cost0[q] += qw[k];
          g.add_edge(np, nq, static_cast<C>(qw[k]), 0);
        }
      }
      for (size_t i = 0; i < n; ++i)
        if (node[i] >= 0) g.add_tweights(node[i], static_cast<C>(qc[alpha][i]), static_cast<C>(cost0[i]));
      g.maxflow();
      ++st.maxflows;
      bool changed = false;
      for (size_t i = 0; i < n; ++i) {
        proposal[i] = labels[i];
        if (node[i] >= 0 && g.what_segment(node[i]) == G::SINK) {
          proposal[i] = alpha;
          changed = true;
        }
      }
      if (!changed) continue;
      const Cap e = int_energy(proposal);
      if (e < current) {
        current = e;
        labels.swap(proposal);
        improved = true;
      }
    }
    ++st.cycles;
    // Before anything reads through an edge (potts_energy does).
    for (const auto& e : edges)
      if (e.first >= n || e.second >= n || e.first == e.second)
        precondition_failed("alpha-expansion: an edge names a vertex out of range or a loop");
    st.energies.push_back(potts_energy(edges, w, cost, labels));
    if (!improved) {
      st.converged = true;
      break;
    }
  }
}

}  // namespace

ExpansionStats alpha_expansion_bk(const Edges& edges, const std::vector<double>& w,
                                  const std::vector<std::vector<double>>& cost, std::vector<std::size_t>& labels,
                                  const ExpansionOptions& opt) {
  ExpansionStats st;
  const size_t L = cost.size(), n = labels.size();
  if (w.size() != edges.size()) precondition_failed("alpha-expansion: edge weights and edges differ in count");
  for (const auto& c : cost)
    if (c.size() != n) precondition_failed("alpha-expansion: costs and vertices differ in count");
  for (size_t l : labels)
    if (l >= L) precondition_failed("alpha-expansion: initial label out of range");
  if (!(opt.resolution > 0)) precondition_failed("alpha-expansion: resolution must be positive");
  if (n > static_cast<size_t>(std::numeric_limits<int>::max() / 2) ||
      edges.size() > static_cast<size_t>(std::numeric_limits<int>::max() / 4))
    precondition_failed("alpha-expansion: graph too large for libmaxflow's int indices");
  // Before anything reads through an edge (potts_energy does).
  for (const auto& e : edges)
    if (e.first >= n || e.second >= n || e.first == e.second)
      precondition_failed("alpha-expansion: an edge names a vertex out of range or a loop");
  st.energies.push_back(potts_energy(edges, w, cost, labels));
  if (n == 0 || L == 0) {
    st.converged = true;
    return st;
  }
  // Each vertex's smallest cost is subtracted first, so costs may be
  // negative (a non-finite cost stays non-finite and is refused by quantise).
  double constant = 0;
  const std::vector<std::vector<double>> shifted = shift_costs_non_negative(cost, &constant);
  std::vector<std::vector<Cap>> qc(L, std::vector<Cap>(n));
  for (size_t l = 0; l < L; ++l)
    for (size_t i = 0; i < n; ++i) qc[l][i] = quantise(shifted[l][i], opt.resolution, "a vertex cost");
  std::vector<Cap> qw(w.size());
  for (size_t k = 0; k < w.size(); ++k) qw[k] = quantise(w[k], opt.resolution, "an edge weight");
  // A vertex's terminal capacity is at most its largest cost plus the
  // weights of its edges.
  std::vector<Cap> bound(n, 0);
  for (size_t i = 0; i < n; ++i)
    for (size_t l = 0; l < L; ++l) bound[i] = std::max(bound[i], qc[l][i]);
  for (size_t k = 0; k < edges.size(); ++k) {
    bound[edges[k].first] += qw[k];
    bound[edges[k].second] += qw[k];
  }
  const Cap worst = *std::max_element(bound.begin(), bound.end());
  if (worst < std::numeric_limits<int>::max() / 2) expand<int>(edges, w, cost, qc, qw, labels, opt, st);
  else expand<Cap>(edges, w, cost, qc, qw, labels, opt, st);
  return st;
}

}  // namespace fb
