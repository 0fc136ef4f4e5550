#pragma once
// Library objects a component keeps from call to call (a cv::BRISK with its
// 47 MB pattern table, a cv::SIFT, ...), built once per thread that uses the
// component at the same time rather than inside every call. A call leases one
// object for its duration: the pool's own if one is free, else it builds
// another, timed into this thread's SetupCosts (harness/core/timed.hpp) so
// that timed_repetitions reports the construction apart from the call. No
// object is used by two threads at once, so nothing is assumed of the
// library object's thread safety; the pool holds at most as many objects as
// calls ran at the same time.
#include <functional>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"

namespace fb {

template <class T>
class ObjectPool {
 public:
  explicit ObjectPool(std::function<T()> make) : make_(std::move(make)) {}
  ObjectPool(const ObjectPool&) = delete;
  ObjectPool& operator=(const ObjectPool&) = delete;

  // One object, the caller's alone until the lease ends.
  class Lease {
   public:
    Lease(const ObjectPool* pool, T obj) : pool_(pool), obj_(std::move(obj)) {}
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() { pool_->put(std::move(obj_)); }
    T& operator*() { return obj_; }
    T* operator->() { return &obj_; }

   private:
    const ObjectPool* pool_;
    T obj_;
  };

  Lease acquire() const {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (!free_.empty()) {
        T obj = std::move(free_.back());
        free_.pop_back();
        return Lease(this, std::move(obj));
      }
    }
    Stopwatch sw;
    T obj = make_();
    SetupCosts& s = this_thread_setup_costs();
    s.cpu_ms += sw.cpu_ms();
    s.wall_ms += sw.wall_ms();
    ++s.count;
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++built_;
    }
    return Lease(this, std::move(obj));
  }

  // Objects built so far (tests).
  size_t built() const {
    std::lock_guard<std::mutex> lock(mu_);
    return built_;
  }

 private:
  void put(T obj) const {
    std::lock_guard<std::mutex> lock(mu_);
    free_.push_back(std::move(obj));
  }

  std::function<T()> make_;
  mutable std::mutex mu_;
  mutable std::vector<T> free_;
  mutable size_t built_ = 0;
};

}  // namespace fb
