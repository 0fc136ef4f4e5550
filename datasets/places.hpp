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
  // Training places outside the map, for FAB-MAP's sampled new-place
  // likelihood (classifiers/new_place.hpp): places made like the world's but
  // not on its graph and never on a route, each seen by a few clean views;
  // outside.frames[k].place indexes them (0 .. outside_places - 1).
  PlaceRoute outside;
  int outside_places = 0;
};

class PlaceDataset {
 public:
  virtual ~PlaceDataset() = default;
  virtual void check() const {}  // data files exist (throws InputError naming the file)
  virtual PlaceWorld load(std::uint64_t seed) const = 0;
  virtual size_t test_routes() const = 0;
  // The names of the world's places (PlaceGraph::names) when they are known
  // before load (the suite's checks use them); empty: known only once loaded.
  virtual std::vector<std::string> place_names() const { return {}; }
  // How many training places outside the map load() gives (PlaceWorld::outside_places).
  virtual int outside_places() const { return 0; }
  virtual Footprint footprint() const { return {}; }  // harness/core/footprint.hpp
};

template <>
struct Kind<PlaceDataset> {
  static constexpr const char* name = "dataset-places";
  static constexpr const char* what = "place dataset";
};

}  // namespace fb
