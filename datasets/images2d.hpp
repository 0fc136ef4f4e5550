#pragma once
// 2D image datasets: a seeded procedural generator and loaders of the real
// images Debian's opencv-doc package ships (including the Oxford Graffiti pair
// with its published homography).
#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "harness/registry.hpp"

namespace fb {

struct ImagePairGT {
  std::string id;      // e.g. "graf3"
  cv::Mat image;       // BGR, 8 bit
  cv::Matx33d H;       // maps the item's image to this one
};

struct ImageItem {
  std::string id;
  cv::Mat image;  // BGR, 8 bit
  std::optional<ImagePairGT> pair;  // a real second view with ground truth, if the dataset has one
};

class ImageDataset {
 public:
  virtual ~ImageDataset() = default;
  // Cheap check that the data is there (files exist); throws InputError naming
  // the file. Called by `validate` and before a run starts.
  virtual void check() const {}
  // Loads or generates the items; throws InputError for unreadable files.
  virtual std::vector<ImageItem> load(std::uint64_t seed) const = 0;
  // Number of items load() returns, and whether they carry real pairs.
  virtual size_t count() const = 0;
  virtual bool has_pairs() const { return false; }
};

template <>
struct Kind<ImageDataset> {
  static constexpr const char* name = "dataset2d";
};

// Directory of the opencv-doc examples: $FEATBENCH_DATA_DIR or the build default.
std::string opencv_doc_dir();
// Reads an image; throws InputError("<path>: ...") when missing or undecodable.
cv::Mat read_image(const std::string& path);
// Reads a 3x3 homography from an OpenCV XML/YAML file or a plain text file of 9 numbers.
cv::Matx33d read_homography(const std::string& path);

// The procedural generator (exposed for tests and benchmarks).
enum class SyntheticKind { Shapes, Checkerboard, Noise };
cv::Mat synthetic_image(SyntheticKind kind, cv::Size size, std::uint64_t seed);

void register_datasets2d(Registry& r);

}  // namespace fb
