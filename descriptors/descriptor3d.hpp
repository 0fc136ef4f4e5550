#pragma once
// 3D descriptor interfaces: local descriptors computed at keypoints with the
// whole cloud as search surface (as the PCL features tutorial, seed 000,
// shows), and global descriptors. Normal estimation and keypoint detection
// are in detectors/detector3d.hpp.
// Radii are given in units of the cloud's mesh resolution, so one suite works
// for clouds of any scale. Every interface is const after construction and
// callable concurrently.
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "detectors/detector3d.hpp"
#include "harness/geometry/cloud3d.hpp"
#include "harness/core/kind.hpp"
#include "harness/core/source.hpp"

namespace fb {

struct Described3D {
  cv::Mat descriptors;      // one CV_32F row per keypoint
  std::vector<char> valid;  // 0: invalid (NaN normal, empty neighbourhood); excluded from matching
};

// Template method: compute() checks the keypoint indices and the mesh
// resolution (finite, >= 0), calls describe() and checks one row (and one validity flag)
// per keypoint.
class Descriptor3D {
 public:
  virtual ~Descriptor3D() = default;
  // `source`: where the cloud came from (used only by descriptors that read
  // features computed elsewhere).
  Described3D compute(const Cloud& surface, const std::vector<int>& keypoints, double mesh_res,
                      const InputSource& source = {}) const;

 protected:
  virtual Described3D describe(const Cloud& surface, const std::vector<int>& keypoints, double mesh_res) const = 0;
  // The same, for a descriptor that needs to know which cloud it is given;
  // the default ignores the source.
  virtual Described3D describe_from(const Cloud& surface, const std::vector<int>& keypoints, double mesh_res,
                                    const InputSource&) const {
    return describe(surface, keypoints, mesh_res);
  }
};

class Global3D {
 public:
  virtual ~Global3D() = default;
  virtual std::vector<float> compute(const Cloud& c, double mesh_res) const = 0;
};

template <>
struct Kind<Descriptor3D> {
  static constexpr const char* name = "descriptor3d";
  static constexpr const char* what = "3D local descriptor";
};
template <>
struct Kind<Global3D> {
  static constexpr const char* name = "global3d";
  static constexpr const char* what = "3D global descriptor";
};

}  // namespace fb
