// HMM cost over long routes: forward filtering and Viterbi, 50 places on a
// corridor ring, `range` frames of random likelihoods (per-frame cost = time /
// frames). Voting against a 50 x 5 view database is not benchmarked yet.
#include <benchmark/benchmark.h>

#include <random>

#include "classifiers/hmm.hpp"

namespace {

fb::Likelihoods random_likelihoods(int frames, int places) {
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(0.01, 1.0);
  fb::Likelihoods l(frames, std::vector<double>(places));
  for (auto& row : l)
    for (auto& v : row) v = u(g);
  return l;
}

fb::PlaceHmm ring(int n) {
  std::vector<std::vector<int>> nb(n);
  for (int i = 0; i < n; ++i) nb[i] = {(i + 1) % n, (i + n - 1) % n};
  return fb::PlaceHmm::from_graph(nb, 0.8, 0.01);
}

void BM_HmmForward(benchmark::State& st) {
  const auto h = ring(50);
  const auto lik = random_likelihoods(static_cast<int>(st.range(0)), 50);
  for (auto _ : st) benchmark::DoNotOptimize(h.filter(lik));
  st.SetItemsProcessed(st.iterations() * st.range(0));
}
BENCHMARK(BM_HmmForward)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_HmmViterbi(benchmark::State& st) {
  const auto h = ring(50);
  const auto lik = random_likelihoods(static_cast<int>(st.range(0)), 50);
  for (auto _ : st) benchmark::DoNotOptimize(h.viterbi(lik));
  st.SetItemsProcessed(st.iterations() * st.range(0));
}
BENCHMARK(BM_HmmViterbi)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace
