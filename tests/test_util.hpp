#pragma once
// Shared test fixtures: images drawn in code with known geometry.
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fbtest {
#define FBTEST_UTIL 1

// A checkerboard of `cell` px squares whose corners lie at origin + (i, j) * cell,
// rendered 8x supersampled so the corners are at subpixel positions. The board
// covers `cols` x `rows` cells on a mid-gray canvas.
inline cv::Mat checkerboard(cv::Size size, cv::Point2d origin, double cell, int cols, int rows,
                            std::vector<cv::Point2d>* inner_corners) {
  const int ss = 8;
  cv::Mat big(size.height * ss, size.width * ss, CV_8U);
  for (int y = 0; y < big.rows; ++y)
    for (int x = 0; x < big.cols; ++x) {
      // Pixel centres of the small image are at integers: big pixel (x, y)
      // covers small coordinates (x + 0.5) / ss - 0.5.
      const double u = (x + 0.5) / ss - 0.5 - origin.x, v = (y + 0.5) / ss - 0.5 - origin.y;
      const int i = static_cast<int>(std::floor(u / cell)), j = static_cast<int>(std::floor(v / cell));
      uchar val = 128;
      if (u >= 0 && v >= 0 && i < cols && j < rows) val = ((i + j) & 1) ? 220 : 30;
      big.at<uchar>(y, x) = val;
    }
  cv::Mat g;
  cv::resize(big, g, size, 0, 0, cv::INTER_AREA);
  if (inner_corners) {
    inner_corners->clear();
    for (int j = 1; j < rows; ++j)
      for (int i = 1; i < cols; ++i) inner_corners->emplace_back(origin.x + i * cell, origin.y + j * cell);
  }
  return g;
}

inline cv::Mat to_gray_for_test(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

// A gtest parameter name from a component name ("sift.opencv" -> "sift_opencv").
inline std::string param_name(std::string n) {
  for (auto& c : n)
    if (c == '.' || c == '-') c = '_';
  return n;
}

inline std::string cli() { return FB_CLI_PATH; }

// A file's whole content ("" if it cannot be read).
inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs a shell command, returns its exit status; stdout+stderr into *out.
inline int run_shell(const std::string& cmd, std::string* out = nullptr) {
  std::string full = cmd + " 2>&1";
  FILE* p = popen(full.c_str(), "r");
  if (!p) return -1;
  std::string text;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) text += buf;
  const int st = pclose(p);
  if (out) *out = text;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace fbtest
