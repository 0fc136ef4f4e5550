#include "datasets/transforms2d.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {
constexpr double kPi = 3.14159265358979323846;

cv::Point2d centre(cv::Size s) { return {(s.width - 1) / 2.0, (s.height - 1) / 2.0}; }

cv::Mat warp(const cv::Mat& src, const cv::Matx33d& H) {
  cv::Mat dst;
  cv::warpPerspective(src, dst, cv::Mat(H), src.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return dst;
}

class Geometric final : public Transform2D {
 public:
  using Make = std::function<cv::Matx33d(cv::Size, double)>;
  explicit Geometric(Make make) : make_(std::move(make)) {}
  TransformedImage apply(const cv::Mat& img, double level, std::uint64_t) const override {
    const cv::Matx33d H = make_(img.size(), level);
    // Shrinking aliases: smooth first so the smaller image is what a camera
    // would record (sigma for a band limit at the new Nyquist rate).
    const double det = std::fabs(cv::determinant(cv::Matx22d(H(0, 0), H(0, 1), H(1, 0), H(1, 1))));
    // The blur goes into a new buffer: `img` is the dataset's shared image
    // (a shallow `cv::Mat src = img` would blur it in place for every later case).
    if (det < 0.98 && std::fabs(H(2, 0)) + std::fabs(H(2, 1)) < 1e-12) {
      const double s = std::sqrt(det);
      const double sigma = 0.5 * std::sqrt(1.0 / (s * s) - 1.0);
      cv::Mat smoothed;
      cv::GaussianBlur(img, smoothed, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT_101);
      return {warp(smoothed, H), H};
    }
    return {warp(img, H), H};
  }

 private:
  Make make_;
};

class Photometric final : public Transform2D {
 public:
  using Fn = std::function<cv::Mat(const cv::Mat&, double, std::uint64_t)>;
  explicit Photometric(Fn fn) : fn_(std::move(fn)) {}
  TransformedImage apply(const cv::Mat& img, double level, std::uint64_t seed) const override {
    return {fn_(img, level, seed), cv::Matx33d::eye()};
  }

 private:
  Fn fn_;
};

void add(Registry& r, const std::string& name, const std::string& doc, LevelSpec level, ParamSchema params,
         std::function<std::unique_ptr<Transform2D>(const ParamSet&)> make) {
  ComponentInfo info;
  info.name = name;
  info.doc = doc;
  info.origin = "native";
  info.params = std::move(params);
  info.extra["level"] =
      json{{"unit", level.unit}, {"min", level.min}, {"max", level.max}, {"identity", level.identity}};
  r.add<Transform2D>(info, std::move(make));
}

struct ViewpointOptions {
  enum class Axis { Vertical, Horizontal };
  double focal_factor = 1.0;
  Axis axis = Axis::Vertical;
};

const ParamBinding<ViewpointOptions>& viewpoint_params() {
  using O = ViewpointOptions;
  using A = O::Axis;
  static const auto b =
      ParamBinding<O>()
          .number("focal_factor", &O::focal_factor, 0.2, 10.0, "camera focal length / image width")
          .choice("axis", &O::axis, EnumTable<A>{{"vertical", A::Vertical}, {"horizontal", A::Horizontal}},
                  "axis of the out-of-plane rotation");
  return b;
}

struct TranslationOptions {
  enum class Direction { X, Y, XY };
  Direction direction = Direction::XY;
};

const ParamBinding<TranslationOptions>& translation_params() {
  using O = TranslationOptions;
  using D = O::Direction;
  static const auto b =
      ParamBinding<O>().choice("direction", &O::direction, EnumTable<D>{{"x", D::X}, {"y", D::Y}, {"xy", D::XY}},
                               "shift along x, y or both by the level");
  return b;
}

struct IlluminationOptions {
  double offset = 0.0;
};

const ParamBinding<IlluminationOptions>& illumination_params() {
  using O = IlluminationOptions;
  static const auto b = ParamBinding<O>().number("offset", &O::offset, -255.0, 255.0, "b in a*I + b (gray levels)");
  return b;
}

struct IlluminationGradientOptions {
  double angle = 0.0;
};

const ParamBinding<IlluminationGradientOptions>& illumination_gradient_params() {
  using O = IlluminationGradientOptions;
  static const auto b = ParamBinding<O>().number("angle", &O::angle, -180.0, 180.0,
                                                 "direction of the gradient (degrees from the x axis)");
  return b;
}

}  // namespace

LevelSpec level_spec(const ComponentInfo& info) {
  const json& l = info.extra.at("level");
  return {l.at("unit").get<std::string>(), l.at("min").get<double>(), l.at("max").get<double>(),
          l.at("identity").get<double>()};
}

cv::Matx33d rotation_homography(cv::Size s, double degrees) {
  const cv::Point2d c = centre(s);
  const double t = degrees * kPi / 180.0, ct = std::cos(t), st = std::sin(t);
  // x' = R (x - c) + c, counter-clockwise on screen for positive angles (y down).
  return cv::Matx33d(ct, st, c.x - ct * c.x - st * c.y, -st, ct, c.y + st * c.x - ct * c.y, 0, 0, 1);
}

cv::Matx33d scale_homography(cv::Size s, double f) {
  const cv::Point2d c = centre(s);
  return cv::Matx33d(f, 0, c.x * (1 - f), 0, f, c.y * (1 - f), 0, 0, 1);
}

cv::Matx33d viewpoint_homography(cv::Size s, double degrees, double focal_factor, bool vertical_axis) {
  // In centred coordinates (u, v) = x - c, the plane point (u, v, 0) rotated
  // by t about the axis and placed at depth f projects to
  //   vertical axis:   (f cos t u, f v) / (f + sin t u)
  //   horizontal axis: (f u, f cos t v) / (f + sin t v)
  // which is exact and the identity at t = 0.
  const cv::Point2d c = centre(s);
  const double f = focal_factor * s.width;
  const double t = degrees * kPi / 180.0, ct = std::cos(t), st = std::sin(t);
  const cv::Matx33d H0 =
      vertical_axis ? cv::Matx33d(f * ct, 0, 0, 0, f, 0, st, 0, f) : cv::Matx33d(f, 0, 0, 0, f * ct, 0, 0, st, f);
  const cv::Matx33d T(1, 0, c.x, 0, 1, c.y, 0, 0, 1), Ti(1, 0, -c.x, 0, 1, -c.y, 0, 0, 1);
  const cv::Matx33d H = T * H0 * Ti;
  return H * (1.0 / H(2, 2));
}

void register_transforms2d(Registry& r) {
  add(r, "rotation", "in-plane rotation about the image centre", {"degrees", -180, 180, 0}, {},
      [](const ParamSet&) { return std::make_unique<Geometric>(rotation_homography); });
  add(r, "scale", "zoom about the image centre (level = scale factor; smoothed before shrinking)",
      {"factor", 0.1, 10, 1}, {}, [](const ParamSet&) { return std::make_unique<Geometric>(scale_homography); });
  add(r, "viewpoint", "out-of-plane tilt of the image plane, seen by a pinhole camera (a homography)",
      {"degrees", -80, 80, 0}, viewpoint_params().schema(), [](const ParamSet& ps) {
        const ViewpointOptions o = viewpoint_params().decode(ps);
        const double ff = o.focal_factor;
        const bool vertical = o.axis == ViewpointOptions::Axis::Vertical;
        return std::make_unique<Geometric>(
            [ff, vertical](cv::Size s, double l) { return viewpoint_homography(s, l, ff, vertical); });
      });
  {
    using D = TranslationOptions::Direction;
    add(r, "translation", "shift by the level in pixels", {"px", -4096, 4096, 0}, translation_params().schema(),
        [](const ParamSet& ps) {
          const D d = translation_params().decode(ps).direction;
          const double fx = d != D::Y ? 1 : 0, fy = d != D::X ? 1 : 0;
          return std::make_unique<Geometric>(
              [fx, fy](cv::Size, double l) { return cv::Matx33d(1, 0, fx * l, 0, 1, fy * l, 0, 0, 1); });
        });
  }
  add(r, "blur", "Gaussian blur (level = sigma in px)", {"sigma_px", 0, 30, 0}, {}, [](const ParamSet&) {
    return std::make_unique<Photometric>([](const cv::Mat& img, double s, std::uint64_t) {
      cv::Mat out;
      if (s <= 0) return img.clone();
      cv::GaussianBlur(img, out, cv::Size(0, 0), s, s, cv::BORDER_REFLECT_101);
      return out;
    });
  });
  add(r, "noise", "additive Gaussian noise, seeded (level = sigma in gray levels)", {"sigma_gray", 0, 128, 0}, {},
      [](const ParamSet&) {
        return std::make_unique<Photometric>([](const cv::Mat& img, double s, std::uint64_t seed) {
          cv::Mat f, n(img.size(), CV_MAKETYPE(CV_32F, img.channels()));
          img.convertTo(f, CV_32F);
          cv::RNG rng(seed);
          rng.fill(n, cv::RNG::NORMAL, 0.0, s);
          cv::Mat out;
          cv::Mat(f + n).convertTo(out, img.type());  // saturating
          return out;
        });
      });
  add(r, "jpeg", "JPEG compression (level = quality)", {"quality", 1, 100, 100}, {}, [](const ParamSet&) {
    return std::make_unique<Photometric>([](const cv::Mat& img, double q, std::uint64_t) {
      std::vector<uchar> buf;
      cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, static_cast<int>(std::lround(q))});
      return cv::imdecode(buf, img.channels() == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    });
  });
  {
    add(r, "illumination", "affine intensity change a*I + b, saturating (level = gain a)", {"gain", 0.05, 5, 1},
        illumination_params().schema(), [](const ParamSet& ps) {
          const double b = illumination_params().decode(ps).offset;
          return std::make_unique<Photometric>([b](const cv::Mat& img, double a, std::uint64_t) {
            cv::Mat out;
            img.convertTo(out, img.type(), a, b);
            return out;
          });
        });
  }
  {
    add(r, "illumination-gradient",
        "multiplicative linear illumination ramp; gain goes from 1 - level/2 to 1 + level/2 across the image",
        {"relative_change", 0, 1.9, 0}, illumination_gradient_params().schema(), [](const ParamSet& ps) {
          const double ang = illumination_gradient_params().decode(ps).angle * kPi / 180.0;
          return std::make_unique<Photometric>([ang](const cv::Mat& img, double s, std::uint64_t) {
            const double ux = std::cos(ang), uy = std::sin(ang);
            const cv::Point2d c = centre(img.size());
            const double half = 0.5 * (std::fabs(ux) * (img.cols - 1) + std::fabs(uy) * (img.rows - 1));
            cv::Mat gain(img.size(), CV_32F);
            for (int y = 0; y < img.rows; ++y) {
              float* g = gain.ptr<float>(y);
              for (int x = 0; x < img.cols; ++x) {
                const double t = half > 0 ? ((x - c.x) * ux + (y - c.y) * uy) / half : 0.0;  // -1 .. 1
                g[x] = static_cast<float>(1.0 + 0.5 * s * t);
              }
            }
            cv::Mat f, out;
            img.convertTo(f, CV_32F);
            std::vector<cv::Mat> ch;
            cv::split(f, ch);
            for (auto& m : ch) m = m.mul(gain);
            cv::merge(ch, f);
            f.convertTo(out, img.type());
            return out;
          });
        });
  }
}

}  // namespace fb
