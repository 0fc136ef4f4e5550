#pragma once
// The registry kind of an interface, without the registry (and its JSON):
// an interface header declares Kind<I> and nothing more of harness/core.
//   template <> struct Kind<Detector2D> {
//     static constexpr const char* name = "detector2d";  // the kind in suites and `list`
//     static constexpr const char* what = "2D detector";  // the interface, in a sentence
//   };
namespace fb {

template <class I>
struct Kind;

}  // namespace fb
