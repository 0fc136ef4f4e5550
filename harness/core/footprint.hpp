#pragma once
// What a task will hold and handle at most, estimated from its suite block
// before anything runs. parse_suite refuses a suite over the limits below
// unless it says "allow_large": true (README: Guarantees); a suite that
// validates then finishes in bounded memory and time.
#include <string>
#include <vector>

namespace fb {

struct Footprint {
  double image_pixels = 0;  // the largest image (0: unknown before loading, small)
  double cloud_points = 0;  // the largest cloud
  double frames = 0;        // images of a places world (routes and exploration)
  double polygons = 0;      // range-scan polygons of every scene together
  double bytes = 0;         // memory the task holds at once, roughly
  double cases = 0;         // cases of the task
};

// Documented limits (README: Guarantees).
struct FootprintLimits {
  static constexpr double image_pixels = 4096.0 * 4096.0;  // 16.8 MP
  static constexpr double cloud_points = 2e6;
  static constexpr double frames = 20000;
  static constexpr double polygons = 3e6;
  static constexpr double bytes = 8.0 * 1024 * 1024 * 1024;  // 8 GiB
  static constexpr double cases = 100000;
};

// One sentence per limit `f` is over (empty: within every limit).
std::vector<std::string> over_limits(const Footprint& f);

}  // namespace fb
