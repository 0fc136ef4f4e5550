#pragma once
// featbench's parallel loops: oneTBB's parallel_for, with the fork and the
// join told to ThreadSanitizer. TBB orders a loop's start and end with atomics
// inside libtbb.so, which TSan does not instrument, so without this every
// read by a worker of data the caller wrote before the loop (and every read
// by the caller of what the workers wrote) is reported as a race. Outside a
// TSan build the annotations compile to nothing. Every parallel loop in the
// project goes through here (scripts/sanitize.sh thread; tests/tsan.supp).
//
// The loops also carry CPU attribution (CpuAccount, AttributedSegment): a
// timed stage (a component call, a training) that runs fb::parallel_for
// loops is charged the CPU time and minor page faults of every thread that
// worked for it, and not those of another task's loop body that one of its
// threads ran while it waited (with tasks side by side, a thread waiting at
// the end of one loop may run chunks of another task's loop). A chunk is
// measured only when its loop was started inside a measured stage or its
// thread is inside one, so unmeasured loops pay nothing.
#include <sys/resource.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <ctime>
#include <utility>

#if defined(__SANITIZE_THREAD__)
#define FB_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define FB_TSAN 1
#endif
#endif

#ifdef FB_TSAN
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace fb {

namespace detail {
// One pair of addresses for every loop: a worker must acquire before it reads
// anything of the loop (even the body's captures), so the address cannot live
// in the body. The price: loops running at the same time (nested ones) are
// also ordered with each other in TSan's eyes, which can hide a race between
// two such loops' bodies.
inline char fork_token = 0, join_token = 0;
#ifdef FB_TSAN
inline void hb_release(void* a) { __tsan_release(a); }
inline void hb_acquire(void* a) { __tsan_acquire(a); }
#else
inline void hb_release(void*) {}
inline void hb_acquire(void*) {}
#endif
}  // namespace detail

// What a measured stage cost over all the threads that worked for it.
struct CpuAccount {
  std::atomic<long long> cpu_ns{0};
  std::atomic<long> minor_faults{0};
  double cpu_ms() const { return 1e-6 * static_cast<double>(cpu_ns.load()); }
};

namespace detail {
struct AttributionState {
  CpuAccount* account = nullptr;  // the stage this thread works for now
  int depth = 0;                  // measured segments open on this thread
  long long nested_ns = 0;        // CPU of segments that ended inside the open ones
  long nested_faults = 0;
};
inline thread_local AttributionState attribution;
inline long long thread_cpu_ns() {
  std::timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<long long>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}
inline long thread_minor_faults() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return u.ru_minflt;
}
}  // namespace detail

// Charges what this thread spends from construction to end() (or
// destruction) to `account` (none: measured only so that an enclosing segment
// is not charged for it), less what segments nested in it charge themselves.
// Segments of one thread end in the reverse order of their start.
class AttributedSegment {
 public:
  explicit AttributedSegment(CpuAccount* account)
      : account_(account), prev_(detail::attribution.account), nested_ns0_(detail::attribution.nested_ns),
        nested_faults0_(detail::attribution.nested_faults), cpu0_(detail::thread_cpu_ns()),
        faults0_(detail::thread_minor_faults()) {
    detail::attribution.account = account;
    ++detail::attribution.depth;
  }
  AttributedSegment(const AttributedSegment&) = delete;
  AttributedSegment& operator=(const AttributedSegment&) = delete;
  ~AttributedSegment() { end(); }
  void end() {
    if (ended_) return;
    ended_ = true;
    detail::AttributionState& st = detail::attribution;
    const long long dt = detail::thread_cpu_ns() - cpu0_;
    const long df = detail::thread_minor_faults() - faults0_;
    if (account_) {
      account_->cpu_ns += dt - (st.nested_ns - nested_ns0_);
      account_->minor_faults += df - (st.nested_faults - nested_faults0_);
    }
    st.nested_ns = nested_ns0_ + dt;
    st.nested_faults = nested_faults0_ + df;
    st.account = prev_;
    --st.depth;
  }

 private:
  CpuAccount* account_;
  CpuAccount* prev_;
  long long nested_ns0_;
  long nested_faults0_;
  long long cpu0_;
  long faults0_;
  bool ended_ = false;
};

namespace detail {
// Runs one chunk of a loop started while `account` was this thread's stage.
template <class F>
void run_chunk(CpuAccount* account, F&& f) {
  if (account == nullptr && attribution.depth == 0) {
    f();
    return;
  }
  AttributedSegment segment(account);
  f();
}
}  // namespace detail

// body(sub-range) over a blocked range (its grain size decides the chunks).
template <class Index, class F>
void parallel_for(const tbb::blocked_range<Index>& range, F&& body) {
  CpuAccount* const account = detail::attribution.account;
  detail::hb_release(&detail::fork_token);
  tbb::parallel_for(range, [&](const tbb::blocked_range<Index>& r) {
    detail::hb_acquire(&detail::fork_token);  // before the closure's captures are read
    detail::run_chunk(account, [&] { body(r); });
    detail::hb_release(&detail::join_token);
  });
  detail::hb_acquire(&detail::join_token);
}

// body(i) for every i in [begin, end), in parallel (chunks as oneTBB's own
// index form makes them: a blocked range of grain 1, auto partitioner).
template <class Index, class F>
void parallel_for(Index begin, Index end, F&& body) {
  if (!(begin < end)) return;
  parallel_for(tbb::blocked_range<Index>(begin, end), [&](const tbb::blocked_range<Index>& r) {
    for (Index i = r.begin(); i != r.end(); ++i) body(i);
  });
}

}  // namespace fb
