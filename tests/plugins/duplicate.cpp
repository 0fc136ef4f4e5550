// A plugin that registers a name the built-in detectors already have (tests/test_plugins.cpp).
#include <featbench/featbench.hpp>

#include <memory>

namespace {
class Nothing final : public fb::Detector2D {
 public:
  bool provides_scale() const override { return false; }
  bool provides_orientation() const override { return false; }

 protected:
  std::vector<cv::KeyPoint> find(const cv::Mat&) const override { return {}; }
};

void add(fb::Registry& r) {
  fb::ComponentInfo i;
  i.name = "harris";
  i.doc = "a second harris";
  r.add<fb::Detector2D>(i, [](const fb::ParamSet&) { return std::make_unique<Nothing>(); });
}
}  // namespace

FEATBENCH_PLUGIN(add)
