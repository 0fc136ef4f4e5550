#pragma once
// Inputs handed to transforms and components are read-only. Dataset images and
// clouds are shared by every case that uses them (and by threads running at the
// same time), and cv::Mat copies are shallow, so a component that writes into
// its input silently changes the numbers of every later case -- and makes them
// depend on the thread count. An InputGuard fingerprints the input before a call
// and checks it afterwards; a change fails the case with InputModified and marks
// the whole run untrustworthy (run_suite then refuses to write a report).
#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

namespace fb {

struct Cloud;

// 64-bit fingerprint of a matrix's pixels (any depth, channels, continuity).
std::uint64_t content_hash(const cv::Mat& m);
// Of a cloud's points and normals.
std::uint64_t content_hash(const Cloud& c);

class InputModified : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

class InputGuard {
 public:
  // `who` names the caller in the error, e.g. "transform scale".
  template <class T>
  InputGuard(std::string who, const T& input)
      : who_(std::move(who)), hash_(content_hash(input)), check_([&input] { return content_hash(input); }) {}
  // Throws InputModified if the input's bytes changed since construction.
  void check() const;

 private:
  std::string who_;
  std::uint64_t hash_;
  std::function<std::uint64_t()> check_;
};

// Returns f() after checking that it left `input` unchanged.
template <class T, class F>
auto guarded(const std::string& who, const T& input, F&& f) {
  InputGuard g(who, input);
  auto r = f();
  g.check();
  return r;
}

// The first violation seen in this process ("" if none): run_suite fails the
// run when it is set, since other cases may have read the modified input.
std::string input_violation();
void reset_input_violation();

}  // namespace fb
