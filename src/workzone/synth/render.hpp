#pragma once
// Pinhole projection and frame rendering for the synthetic drive. The trace and the ground truth use the
// same projection (label_box) as the pixels, so a box in perception.jsonl is where the object was drawn.
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/synth/scenario.hpp"

namespace workzone::synth {

/// Forward camera at the ego lane centre, optical axis parallel to the road (horizon at cy).
struct Camera {
  double focal_px = 816.0;  // 0.85 * width: ~60 degree horizontal field of view, like a dash camera
  double cx = 480.0;
  double cy = 227.0;      // horizon at 42% of the height leaves most of the frame to the road
  double height_m = 1.4;  // camera above the road
  int width = 960;
  int height = 540;
  double near_m = 1.5;  // objects closer than this are behind the windscreen line and not drawn

  static Camera for_size(int width, int height);
};

/// Scale and ground anchor of an upright object at one depth: object-local metres (dx right, dy up from the
/// road) map to pixels as (u0 + s * dx, v0 - s * dy).
struct Billboard {
  double u0 = 0.0;
  double v0 = 0.0;
  double s = 0.0;  // pixels per metre at this depth
  double depth = 0.0;
  cv::Point2d at(double dx, double dy) const { return {u0 + s * dx, v0 - s * dy}; }
};

std::optional<Billboard> billboard(const Camera& camera, const SceneObject& object, double camera_z,
                                   double t);

/// The object's labelled box in pixels, unclipped; nullopt when behind the near plane.
std::optional<cv::Rect2d> label_box(const Camera& camera, const SceneObject& object, double camera_z,
                                    double t);

struct RenderConfig {
  // Sensor noise std in grey levels (0 = off). 3 is a clean daytime sensor; 8 looks like dusk.
  double noise_std = 3.0;
  bool blur = true;      // 3x3 Gaussian: softens the aliased polygon edges as a real lens would
  int jpeg_quality = 0;  // 1-100 round-trips each frame through JPEG for blocking artefacts; 0 = off
  // Degradations (all 0 = off, the default, so existing clips are unchanged):
  double blur_sigma =
      0.0;             // extra Gaussian blur in pixels (defocus, dirty windscreen); 1.5 softens 10 px digits
  double rain = 0.0;   // 0-1: density of bright rain streaks plus a slight contrast loss
  double night = 0.0;  // 0-1: gamma darkening; bright (retro-reflective, LED) pixels keep most of their level
  double glare = 0.0;  // 0-1: a low sun's veiling glare, brightest top right, lifting the blacks
};

/// Renders frames of one scenario; owns the static background and noise tiles so frames are cheap.
class Renderer {
 public:
  Renderer(const Scenario& scenario, const Camera& camera, const RenderConfig& config);
  /// Frame at time t (camera at speed * t), a pure function of t. `out` is reused between calls.
  void render(double t, cv::Mat& out);

 private:
  void draw_ground(cv::Mat& img, double camera_z) const;
  void degrade(double t, cv::Mat& img) const;

  const Scenario& scenario_;
  Camera camera_;
  RenderConfig config_;
  cv::Mat background_;
  std::vector<cv::Mat> noise_plus_, noise_minus_;
  std::vector<std::pair<double, std::size_t>> order_;
};

}  // namespace workzone::synth
