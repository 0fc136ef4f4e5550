// Timed series (harness/core/timed.hpp) and kept library objects
// (harness/core/pool.hpp): the series length policy, setup cost taken out of
// the call and reported apart, per-call resource figures, and OpenCV wrappers
// that build their cv::Feature2D once yet give what a fresh object gives.
#include <gtest/gtest.h>

#include <opencv2/features2d.hpp>

#include <tbb/task_arena.h>

#include <chrono>
#include <thread>
#include <vector>

#include "datasets/images2d.hpp"
#include "descriptors/descriptor2d.hpp"
#include "detectors/detector2d.hpp"
#include "harness/app/builtin.hpp"
#include "harness/core/parallel.hpp"
#include "harness/core/pool.hpp"
#include "harness/core/timed.hpp"
#include "harness/tasks/task.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

struct MinTime {
  double before = series_min_time();
  explicit MinTime(double s) { set_series_min_time(s); }
  ~MinTime() { set_series_min_time(before); }
};

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

// Spins until this thread has used `ms` of CPU time (whatever the load).
void spin_cpu_ms(double ms) {
  const long long end = detail::thread_cpu_ns() + static_cast<long long>(ms * 1e6);
  volatile unsigned x = 1;
  while (detail::thread_cpu_ns() < end) x = x * 1664525u + 1013904223u;
}

TEST(TimedSeries, StopsAtTheMinimumTimeOrTheMaximumCount) {
  std::vector<double> w, c;
  {
    const MinTime m(0);  // 0: always the maximum count
    timed_repetitions(5, w, c, [] { sleep_ms(1); });
    EXPECT_EQ(w.size(), 5u);
  }
  {
    // 30 ms calls against 0.05 s: the second call reaches it (30 + 30 >= 50), so 2 of 10.
    const MinTime m(0.05);
    w.clear();
    c.clear();
    timed_repetitions(10, w, c, [] { sleep_ms(30); });
    EXPECT_EQ(w.size(), 2u);
    // A cheap call runs the maximum count.
    w.clear();
    c.clear();
    timed_repetitions(4, w, c, [] {});
    EXPECT_EQ(w.size(), 4u);
    // A call over the minimum time runs once.
    w.clear();
    c.clear();
    const int v = timed_repetitions(3, w, c, [] {
      sleep_ms(60);
      return 7;
    });
    EXPECT_EQ(w.size(), 1u);
    EXPECT_EQ(v, 7);
  }
}

TEST(TimedSeries, SetupInsideACallIsTakenOutAndReported) {
  const MinTime m(0);
  // The pool builds its object on this thread's first lease only: a 40 ms
  // constructor, a 5 ms call.
  ObjectPool<int> pool([] {
    sleep_ms(40);
    return 1;
  });
  std::vector<double> w, c;
  ChildTiming t;
  timed_repetitions(3, w, c, &t, [&] {
    auto lease = pool.acquire();
    sleep_ms(5);
    return *lease;
  });
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(pool.built(), 1u);
  EXPECT_EQ(t.setup.count, 1);
  EXPECT_GE(t.setup.wall_ms, 39.0);
  // Every call, the first included, shows the 5 ms of work (a sleep never
  // returns early) and not the constructor: had the setup stayed in, the first
  // call would last at least setup.wall_ms. (No upper bound in milliseconds: a
  // sleep's overshoot on a loaded machine is unbounded; speed is for bench/.)
  for (double x : w) EXPECT_GE(x, 4.5);
  EXPECT_LT(w[0], t.setup.wall_ms);
  const json j = timing_json(w, c, &t);
  EXPECT_EQ(j["setup"]["objects"], 1);
  ASSERT_TRUE(j.contains("minor_faults"));
  EXPECT_EQ(j["minor_faults"]["samples"].size(), 3u);
  EXPECT_EQ(j["rss_growth_kb"]["samples"].size(), 3u);
}

TEST(TimedSeries, MinorFaultsCountFreshMemory) {
  const MinTime m(0);
  std::vector<double> w, c;
  ChildTiming t;
  // 64 MiB touched once per call, in a block glibc maps afresh (above any
  // mmap threshold, 32 MiB at most): about 16384 faults of 4 KiB pages
  // (fewer with transparent huge pages; at least 1/512 of that then).
  timed_repetitions(2, w, c, &t, [] {
    std::vector<char> v(64 << 20, 1);
    return static_cast<int>(v[12345]);
  });
  ASSERT_EQ(t.minor_faults.size(), 2u);
  for (double f : t.minor_faults) EXPECT_GE(f, 16384 / 512);
  std::vector<double> w2, c2;
  ChildTiming t2;
  timed_repetitions(2, w2, c2, &t2, [] { return 1; });
  for (double f : t2.minor_faults) EXPECT_LT(f, 16);
}

// A timed call is charged the CPU of every thread that ran its parallel loop:
// 8 bodies of 5 ms CPU each are 40 ms, however the two threads share them (on
// a loaded machine the caller may run them all). This thread's clock alone
// would show only its own share.
TEST(CpuAttribution, ATimedCallIsChargedItsLoopOnEveryThread) {
  const MinTime m(0);
  tbb::task_arena arena(2);
  std::vector<double> w, c;
  arena.execute([&] { timed_repetitions(1, w, c, [] { fb::parallel_for(0, 8, [](int) { spin_cpu_ms(5); }); }); });
  ASSERT_EQ(c.size(), 1u);
  // The clocks' own cost and the loop's bookkeeping: well within 25%.
  EXPECT_NEAR(c[0], 40.0, 10.0);
}

// What a thread does for another stage while inside a measured one (a nested
// segment: a chunk of another task's loop, a task started by a waiting
// thread) is charged there, not to the enclosing stage. Hand-made nesting on
// one thread: 5 ms own + 10 ms for B + 7 ms for nobody + 3 ms own.
TEST(CpuAttribution, NestedSegmentsAreTakenOutOfTheEnclosingOne) {
  CpuAccount a, b;
  {
    AttributedSegment outer(&a);
    spin_cpu_ms(5);
    {
      AttributedSegment inner(&b);
      spin_cpu_ms(10);
    }
    {
      AttributedSegment nobody(nullptr);
      spin_cpu_ms(7);
    }
    spin_cpu_ms(3);
  }
  EXPECT_NEAR(a.cpu_ms(), 8.0, 1.0);
  EXPECT_NEAR(b.cpu_ms(), 10.0, 1.0);
  EXPECT_EQ(detail::attribution.depth, 0);
  EXPECT_EQ(detail::attribution.account, nullptr);
}

// A stage measured once (Meter) gets the same figures as a timed call: its
// loop's CPU on every thread, and the page faults of fresh memory (as
// MinorFaultsCountFreshMemory), and timing_json writes them.
TEST(CpuAttribution, AMeterGivesCpuAndFaultsOfTheStage) {
  tbb::task_arena arena(2);
  Meter::Reading r;
  arena.execute([&] {
    Meter meter;
    fb::parallel_for(0, 4, [](int) { spin_cpu_ms(5); });
    std::vector<char> v(64 << 20, 1);
    EXPECT_EQ(v[4321], 1);
    r = meter.stop();
  });
  EXPECT_GE(r.cpu_ms, 18.0);
  EXPECT_GE(r.minor_faults, 16384 / 512);
  const json t = timing_json(r);
  EXPECT_EQ(t["repetitions"], 1);
  EXPECT_EQ(t["minor_faults"]["samples"].size(), 1u);
  EXPECT_TRUE(t.contains("rss_growth_kb"));
}

// The wrappers keep their cv::Feature2D; its results must be those of a fresh
// object, call after call (OpenCV's own result is the reference).
TEST(OpenCvWrappers, KeptObjectsGiveWhatAFreshObjectGives) {
  const Registry& reg = builtin_registry();
  const cv::Mat img = fbtest::to_gray_for_test(synthetic_image(SyntheticKind::Shapes, {320, 240}, 3));
  for (const char* name : {"brisk.opencv", "orb.opencv", "sift.opencv", "akaze.opencv", "fast.opencv"}) {
    const auto det = reg.create<Detector2D>(reg.resolve(name, "detector2d", "$"));
    const std::vector<cv::KeyPoint> k1 = det->detect(img), k2 = det->detect(img);
    ASSERT_EQ(k1.size(), k2.size()) << name;
    EXPECT_GT(k1.size(), 10u) << name;
    for (size_t i = 0; i < k1.size(); ++i) {
      EXPECT_EQ(k1[i].pt, k2[i].pt) << name;
      EXPECT_EQ(k1[i].size, k2[i].size) << name;
    }
  }
  std::vector<cv::KeyPoint> fresh_kps;
  cv::BRISK::create(30, 3, 1.0f)->detect(img, fresh_kps);
  const auto brisk = reg.create<Detector2D>(reg.resolve("brisk.opencv", "detector2d", "$"));
  EXPECT_EQ(brisk->detect(img).size(), fresh_kps.size());
  for (const char* name : {"brisk.opencv", "orb.opencv", "sift.opencv"}) {
    const auto d = reg.create<Descriptor2D>(reg.resolve(name, "descriptor2d", "$"));
    const Described a = d->compute(img, fresh_kps), b = d->compute(img, fresh_kps);
    ASSERT_EQ(a.descriptors.rows, b.descriptors.rows) << name;
    EXPECT_EQ(cv::norm(a.descriptors, b.descriptors, cv::NORM_INF), 0.0) << name;
  }
  // brisk.opencv's descriptor against a fresh cv::BRISK on the same keypoints.
  std::vector<cv::KeyPoint> k = fresh_kps;
  cv::Mat ref;
  cv::BRISK::create()->compute(img, k, ref);
  const auto d = reg.create<Descriptor2D>(reg.resolve("brisk.opencv", "descriptor2d", "$"));
  const Described got = d->compute(img, fresh_kps);
  ASSERT_EQ(got.descriptors.rows, ref.rows);
  EXPECT_EQ(cv::norm(got.descriptors, ref, cv::NORM_HAMMING), 0.0);
}

}  // namespace
