// knn-codebook and mrf.alpha-expansion (classifiers/scan_classifier.hpp).
//
// knn-codebook (MMM seed, section V): per class, k-means++ (cv::kmeans with
// KMEANS_PP_CENTERS, cv::theRNG() seeded per class on the calling thread) over
// the LSH of that class's training polygons, so no class dominates the
// codebook (classes clustered in parallel); a cluster's entry is the mean histogram (k-means' centre). At test
// time the n nearest entries (squared L2, brute force: |q|^2 + |c|^2 - 2 q.c
// with the cross terms as one OpenBLAS sgemm per block of polygons) vote, and
// the votes per class divided by n are P^s.
//
// mrf.alpha-expansion (section VI): one node per polygon, node potential
// phi_i(l) = w_s P^s_i(l) + w_o P^o_i(l) (equation 4; P^o from object-features
// when the task has them, else the w_o term is absent), Potts edge potentials phi_L (same label) and phi_S
// (different) between polygons sharing an edge. As energies (-log):
// D_i(l) = -log(phi_i(l) + epsilon) and, dropping the constant -log phi_L
// per edge, V = log(phi_L / phi_S) when the labels differ, 0 otherwise. Solved
// by alpha-expansion from the argmax labelling: natively over libmaxflow's
// Boykov-Kolmogorov max-flow on integer capacities (solver "bk", the default,
// per-cycle energies recorded) or by CGAL's alpha_expansion_graphcut (solvers
// "cgal", "cgal-csr"), both on costs rounded to multiples of `resolution`.
#include <cblas.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include "classifiers/scan_classifier.hpp"
#include "harness/core/build_options.hpp"
#include "harness/core/parallel.hpp"
#include "descriptors/descriptor3d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/util.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/registry.hpp"

namespace fb {

std::vector<int> argmax_rows(const cv::Mat& p) {
  std::vector<int> out(p.rows, 0);
  for (int i = 0; i < p.rows; ++i) {
    const float* r = p.ptr<float>(i);
    for (int c = 1; c < p.cols; ++c)
      if (r[c] > r[out[i]]) out[i] = c;
  }
  return out;
}

double potts_energy(const Edges& edges, const std::vector<double>& w, const std::vector<std::vector<double>>& cost,
                    const std::vector<std::size_t>& labels) {
  double e = 0;
  for (size_t i = 0; i < labels.size(); ++i) e += cost[labels[i]][i];
  for (size_t k = 0; k < edges.size(); ++k)
    if (labels[edges[k].first] != labels[edges[k].second]) e += w[k];
  return e;
}

ScanFeatures describe_polygons(const Descriptor3D& d, const ScanPolygons& p) {
  Cloud c;
  c.points = p.centroid;
  c.normals = p.normal;
  std::vector<int> all(p.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  Described3D out = d.compute(c, all, 0.0);
  ScanFeatures f;
  f.polygons = &p;
  f.lsh = out.descriptors;
  f.valid = std::move(out.valid);
  return f;
}

std::vector<std::vector<double>> shift_costs_non_negative(const std::vector<std::vector<double>>& cost,
                                                          double* constant) {
  std::vector<std::vector<double>> out = cost;
  *constant = 0;
  if (cost.empty()) return out;
  for (size_t i = 0; i < cost[0].size(); ++i) {
    double lo = cost[0][i];
    for (const auto& c : cost) lo = std::min(lo, c[i]);
    for (auto& c : out) c[i] -= lo;
    *constant += lo;
  }
  return out;
}

namespace {

class CodebookModel final : public PolygonModel {
 public:
  cv::Mat entries_;         // CV_32F, one row per cluster centre
  std::vector<int> label_;  // class of each entry
  int classes_ = 0, n_ = 0;

  size_t entries() const override { return static_cast<size_t>(entries_.rows); }

  cv::Mat predict(const ScanFeatures& f) const override {
    static std::once_flag once;
    std::call_once(once, [] { openblas_set_num_threads(1); });  // polygons run in parallel blocks
    const int n = f.lsh.rows, m = entries_.rows, d = entries_.cols;
    cv::Mat out(n, classes_, CV_32F, cv::Scalar(1.0f / classes_));
    if (n == 0 || m == 0) return out;
    if (f.lsh.cols != d) precondition_failed("descriptor length differs from the codebook's");
    std::vector<float> en(m);
    for (int j = 0; j < m; ++j) en[j] = static_cast<float>(cv::norm(entries_.row(j), cv::NORM_L2SQR));
    const int nn = std::min(n_, m);
    constexpr int kBlock = 512;
    const cv::Mat q = f.lsh.isContinuous() ? f.lsh : f.lsh.clone();
    fb::parallel_for(0, (n + kBlock - 1) / kBlock, [&](int b) {
      const int i0 = b * kBlock, rows = std::min(kBlock, n - i0);
      std::vector<float> dist(static_cast<size_t>(rows) * m);
      cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, rows, m, d, -2.0f, q.ptr<float>(i0),
                  static_cast<int>(q.step1()), entries_.ptr<float>(0), static_cast<int>(entries_.step1()), 0.0f,
                  dist.data(), m);
      std::vector<std::pair<float, int>> row(m);
      for (int r = 0; r < rows; ++r) {
        const int i = i0 + r;
        if (!f.valid.empty() && !f.valid[i]) continue;
        const float qn = static_cast<float>(cv::norm(q.row(i), cv::NORM_L2SQR));
        for (int j = 0; j < m; ++j) row[j] = {std::max(0.0f, dist[static_cast<size_t>(r) * m + j] + qn + en[j]), j};
        std::nth_element(row.begin(), row.begin() + (nn - 1), row.end());
        float* o = out.ptr<float>(i);
        std::fill(o, o + classes_, 0.0f);
        for (int k = 0; k < nn; ++k) o[label_[row[k].second]] += 1.0f / nn;
      }
    });
    return out;
  }
};

struct KnnCodebookOptions {
  int clusters = 100;
  int neighbours = 50;
  int iterations = 20;
  int attempts = 1;
};

const ParamBinding<KnnCodebookOptions>& knn_codebook_params() {
  using O = KnnCodebookOptions;
  static const auto b = ParamBinding<O>()
                            .integer("clusters", &O::clusters, 1, 100000, "k-means clusters per class (the paper: 100)")
                            .integer("neighbours", &O::neighbours, 1, 100000,
                                     "n nearest codebook entries voting for P^s (the paper: 100 of 1000)")
                            .integer("iterations", &O::iterations, 1, 1000, "k-means iterations")
                            .integer("attempts", &O::attempts, 1, 20, "k-means attempts (best compactness kept)");
  return b;
}

class KnnCodebook final : public PolygonClassifier {
 public:
  explicit KnnCodebook(KnnCodebookOptions o) : o_(o) {}

  std::unique_ptr<PolygonModel> train(const std::vector<ScanFeatures>& scenes, int classes,
                                      std::uint64_t seed) const override {
    auto model = std::make_unique<CodebookModel>();
    model->classes_ = classes;
    model->n_ = o_.neighbours;
    int d = 0;
    for (const auto& s : scenes) d = std::max(d, s.lsh.cols);
    // Classes in parallel; each seeds cv::theRNG() of the thread that runs it
    // right before its kmeans, so the codebook does not depend on threading.
    std::vector<cv::Mat> per_class(classes);
    fb::parallel_for(0, classes, [&](int c) {
      cv::Mat data(0, d, CV_32F);
      for (const auto& s : scenes)
        for (int i = 0; i < s.lsh.rows; ++i)
          if ((s.valid.empty() || s.valid[i]) && s.polygons->label[i] == c) data.push_back(s.lsh.row(i));
      if (data.rows == 0) return;
      const int k = std::min(o_.clusters, data.rows);
      if (k == data.rows) {
        per_class[c] = data.clone();
        return;
      }
      cv::Mat centres, assign;
      cv::theRNG().state = mix_seed(seed, "knn-codebook:class:" + std::to_string(c)) | 1;
      cv::kmeans(data, k, assign,
                 cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, o_.iterations, 1e-5), o_.attempts,
                 cv::KMEANS_PP_CENTERS, centres);
      per_class[c] = centres;
    });
    std::vector<cv::Mat> parts;
    for (int c = 0; c < classes; ++c) {
      if (per_class[c].empty()) continue;
      parts.push_back(per_class[c]);
      model->label_.insert(model->label_.end(), per_class[c].rows, c);
    }
    if (parts.empty()) precondition_failed("knn-codebook: no training polygon has a descriptor");
    cv::vconcat(parts, model->entries_);
    return model;
  }

 private:
  KnnCodebookOptions o_;
};

struct MrfOptions {
  enum class Solver { Bk, Cgal, CgalCsr };
  double phi_s = 0.1;
  double phi_l = 1.5;
  double w_s = 1.0;
  double w_o = 0.2;
  double epsilon = 1e-3;
  Solver solver = Solver::Bk;
  double resolution = 1e-6;
  int max_cycles = 100;
};

const ParamBinding<MrfOptions>& mrf_params() {
  using O = MrfOptions;
  using S = O::Solver;
  static const auto b =
      ParamBinding<O>()
          .number("phi_s", &O::phi_s, 1e-9, 1e9, "edge potential for different labels (the paper: 0.1)")
          .number("phi_l", &O::phi_l, 1e-9, 1e9, "edge potential for equal labels (the paper: 1.5)")
          .number("w_s", &O::w_s, 1e-9, 1e9, "weight of the shape distribution P^s (the paper: 1.0)")
          .number("w_o", &O::w_o, 0.0, 1e9, "weight of the object distribution P^o when given (the paper: 0.2)")
          .number("epsilon", &O::epsilon, 1e-12, 1.0, "floor added inside the log of the node potential")
          .choice("solver", &O::solver, EnumTable<S>{{"bk", S::Bk}, {"cgal", S::Cgal}, {"cgal-csr", S::CgalCsr}},
                  "bk: native expansion loop over libmaxflow (integer capacities, per-cycle energies); cgal / "
                  "cgal-csr (FEATBENCH_WITH_CGAL=ON builds): "
                  "CGAL::alpha_expansion_graphcut with Boost's adjacency_list / compressed_sparse_row max-flow")
          .number("resolution", &O::resolution, 0.0, 1.0,
                  "costs rounded to multiples of this before the max-flow (bk needs > 0; 0: CGAL without rounding)")
          .integer("max_cycles", &O::max_cycles, 1, 100000,
                   "bk: stop after this many expansion cycles (the record says if it converged)");
  return b;
}

class MrfAlphaExpansion final : public LabelSmoother {
 public:
  explicit MrfAlphaExpansion(MrfOptions o) : o_(o) {}

  SmoothResult smooth(const ScanPolygons& g, const cv::Mat& p, const cv::Mat* po) const override {
    const size_t n = g.size();
    if (static_cast<size_t>(p.rows) != n || (po && (po->rows != p.rows || po->cols != p.cols)))
      precondition_failed("distributions and polygons differ in count");
    const int L = p.cols;
    std::vector<std::vector<double>> cost(L, std::vector<double>(n));
    cv::Mat phi = o_.w_s * p;
    if (po) phi += o_.w_o * *po;
    for (size_t i = 0; i < n; ++i) {
      const float* r = phi.ptr<float>(static_cast<int>(i));
      for (int l = 0; l < L; ++l) cost[l][i] = -std::log(r[l] + o_.epsilon);
    }
    Edges edges;
    for (size_t i = 0; i < n; ++i)
      for (int j : g.adjacency[i])
        if (static_cast<size_t>(j) > i) edges.emplace_back(i, static_cast<size_t>(j));
    const std::vector<double> w(edges.size(), std::log(o_.phi_l / o_.phi_s));
    const std::vector<int> init = argmax_rows(phi);
    std::vector<std::size_t> labels(init.begin(), init.end());
    SmoothResult res;
    res.energy_initial = potts_energy(edges, w, cost, labels);
    if (o_.solver == MrfOptions::Solver::Bk) {
      ExpansionOptions opt;
      opt.resolution = o_.resolution;
      opt.max_cycles = o_.max_cycles;
      ExpansionStats st = alpha_expansion_bk(edges, w, cost, labels, opt);
      res.cycle_energies = std::move(st.energies);
      res.converged = st.converged;
    } else {
#if FB_BUILT(CGAL)
      alpha_expansion(edges, w, cost, labels,
                      o_.solver == MrfOptions::Solver::CgalCsr ? MaxFlowGraph::CompressedSparseRow
                                                               : MaxFlowGraph::AdjacencyList,
                      o_.resolution);
#else
      precondition_failed("mrf.alpha-expansion: CGAL solver in a build without CGAL");  // refused by the check
#endif
    }
    res.energy_final = potts_energy(edges, w, cost, labels);
    res.labels.assign(labels.begin(), labels.end());
    return res;
  }

 private:
  MrfOptions o_;
};

}  // namespace

void register_scan_classifiers(Registry& r) {
  {
    ComponentInfo i;
    i.name = "knn-codebook";
    i.doc = "MMM seed: per-class k-means++ codebook of LSH; P^s from the n nearest entries (brute-force sgemm)";
    i.origin = "native";
    i.params = knn_codebook_params().schema();
    i.extra["role"] = kRolePolygonClassifier;
    r.add<PolygonClassifier>(i, [](const ParamSet& p) {
      return std::make_unique<KnnCodebook>(knn_codebook_params().decode(p));
    });
  }
  {
    ComponentInfo i;
    i.name = "mrf.alpha-expansion";
    i.doc = "MMM seed: Potts MRF over the polygon adjacency, -log(w_s P^s + w_o P^o) data term, solved by "
            "alpha-expansion: native over libmaxflow's Boykov-Kolmogorov max-flow, or CGAL's alpha_expansion_graphcut";
    i.origin = "native";
    i.params = mrf_params().schema();
    i.check = [](const ParamSet& p, const std::string& path) {
      if (!(p.get_double("phi_l") > p.get_double("phi_s")))
        throw InputError(path, "phi_l must exceed phi_s (equal labels must be favoured)");
      if (p.get_string("solver") == "bk" && !(p.get_double("resolution") > 0))
        throw InputError(path, "solver bk needs resolution > 0 (integer capacities)");
      if (!FB_BUILT(CGAL) && p.get_string("solver") != "bk")
        throw InputError(path + ".solver",
                         "'" + p.get_string("solver") + "' needs featbench built with FEATBENCH_WITH_CGAL=ON");
    };
    i.extra["role"] = kRoleLabelSmoother;
    r.add<LabelSmoother>(i,
                         [](const ParamSet& p) { return std::make_unique<MrfAlphaExpansion>(mrf_params().decode(p)); });
  }
}

}  // namespace fb
