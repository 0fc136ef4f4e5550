// scripts/sanitize.sh thread builds this with TSan and requires one race report at
// the marked line: the annotations and tests/tsan.supp must not hide real races.
#include "harness/core/parallel.hpp"
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>
int main() {
  std::vector<int> v(1000, 1);  // written before the loop, read inside: ordered by the annotations
  long sum = 0;                 // a real race
  std::vector<long> out(1000);
  fb::parallel_for(size_t(0), v.size(), [&](size_t i) {
    out[i] = v[i] * 2;
    // Slow enough (0.2 s in all) that TBB's workers always join the loop: on a
    // loaded machine a loop of cheap bodies may run on the caller alone, and
    // then there is no race to report (seen once in sanitize.sh).
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    if (i % 100 == 0) sum += out[i]; /* RACE */
  });
  long total = 0;
  for (long x : out) total += x;  // read after the loop: ordered
  std::printf("%ld %ld\n", total, sum);
}
