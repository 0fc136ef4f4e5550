#pragma once
// Place-recognition worlds: a topological map (places connected by a graph)
// and routes through it, each frame a view of its place with the place as
// ground truth. The seeded synthetic world lives in datasets/places.cpp.
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "harness/core/kind.hpp"
#include "harness/core/footprint.hpp"

namespace fb {

struct PlaceGraph {
  std::vector<std::string> names;            // one per place ("p0", ...)
  std::vector<std::vector<int>> neighbours;  // undirected: j in neighbours[i] iff i in neighbours[j]
  int size() const { return static_cast<int>(names.size()); }
};

struct PlaceFrame {
  cv::Mat gray;           // 8-bit single channel
  int place = 0;          // ground truth
  bool boundary = false;  // part of the view shows a neighbouring place
  bool degraded = false;  // heavy blur / noise / illumination / viewpoint
  bool occluded = false;  // mostly covered by texture of another place
};

struct PlaceRoute {
  std::string id;  // "exploration", "train-0", "test-0", ...
  std::vector<PlaceFrame> frames;
};

struct PlaceWorld {
  PlaceGraph graph;
  PlaceRoute exploration;            // visits every place; the database is built from it
  std::vector<PlaceRoute> training;  // unlabelled routes for Baum-Welch
  std::vector<PlaceRoute> test;
};

class PlaceDataset {
 public:
  virtual ~PlaceDataset() = default;
  virtual void check() const {}  // data files exist (throws InputError naming the file)
  virtual PlaceWorld load(std::uint64_t seed) const = 0;
  virtual size_t test_routes() const = 0;
  virtual Footprint footprint() const { return {}; }  // harness/core/footprint.hpp
};

template <>
struct Kind<PlaceDataset> {
  static constexpr const char* name = "dataset-places";
  static constexpr const char* what = "place dataset";
};

}  // namespace fb
