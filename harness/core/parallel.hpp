#pragma once
// featbench's parallel loops: oneTBB's parallel_for, with the fork and the
// join told to ThreadSanitizer. TBB orders a loop's start and end with atomics
// inside libtbb.so, which TSan does not instrument, so without this every
// read by a worker of data the caller wrote before the loop (and every read
// by the caller of what the workers wrote) is reported as a race. Outside a
// TSan build the annotations compile to nothing. Every parallel loop in the
// project goes through here (scripts/sanitize.sh thread; tests/tsan.supp).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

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

// body(i) for every i in [begin, end), in parallel.
template <class Index, class F>
void parallel_for(Index begin, Index end, F&& body) {
  detail::hb_release(&detail::fork_token);
  tbb::parallel_for(begin, end, [&](Index i) {
    detail::hb_acquire(&detail::fork_token);  // before the closure's captures are read
    body(i);
    detail::hb_release(&detail::join_token);
  });
  detail::hb_acquire(&detail::join_token);
}

// body(sub-range) over a blocked range (its grain size decides the chunks).
template <class Index, class F>
void parallel_for(const tbb::blocked_range<Index>& range, F&& body) {
  detail::hb_release(&detail::fork_token);
  tbb::parallel_for(range, [&](const tbb::blocked_range<Index>& r) {
    detail::hb_acquire(&detail::fork_token);
    body(r);
    detail::hb_release(&detail::join_token);
  });
  detail::hb_acquire(&detail::join_token);
}

}  // namespace fb
