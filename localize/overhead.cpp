#include "stepmap/localize/overhead.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/blobs.h"

namespace stepmap::localize {

namespace {

constexpr double kPi = std::numbers::pi;

double wrap(double a) {
  return std::remainder(a, 2 * kPi);
}

double grey_of(const std::uint8_t* px) {
  return (px[0] + px[1] + px[2]) / 3.0;
}

// The 2D rigid transform (rotation angle, translation) that best maps model onto observed.
struct Fit2D {
  double yaw = 0;
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  double rms = 0;
};
Fit2D fit_2d(const std::array<Eigen::Vector2d, 3>& model,
             const std::array<Eigen::Vector2d, 3>& observed) {
  Eigen::Vector2d mm = Eigen::Vector2d::Zero(), mo = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < 3; ++i) {
    mm += model[i] / 3.0;
    mo += observed[i] / 3.0;
  }
  double s = 0, c = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector2d a = model[i] - mm, b = observed[i] - mo;
    c += a.dot(b);
    s += a.x() * b.y() - a.y() * b.x();
  }
  Fit2D f;
  f.yaw = std::atan2(s, c);
  const Eigen::Rotation2Dd R(f.yaw);
  f.t = mo - R * mm;
  double sum = 0;
  for (std::size_t i = 0; i < 3; ++i) sum += (R * model[i] + f.t - observed[i]).squaredNorm();
  f.rms = std::sqrt(sum / 3);
  return f;
}

}  // namespace

Status validate(const OverheadCamera& c) {
  STEPMAP_TRY(validate(c.camera));
  STEPMAP_TRY(validate_pose(c.T_world_cam, "T_world_cam"));
  if (!(c.T_world_cam.translation().z() > 0.2)) {
    return make_error("overhead camera: its centre is " +
                      std::to_string(c.T_world_cam.translation().z()) +
                      " m above the floor; a floor pose puts it above (z > 0.2 m)");
  }
  // The optical axis (camera z) must point down to see the floor.
  if (!(c.T_world_cam.linear().col(2).z() < -0.5)) {
    return make_error("overhead camera: its optical axis does not point down at the floor");
  }
  return ok_status();
}

Result<Eigen::Vector2d> floor_point(const OverheadCamera& c, const Eigen::Vector2d& pixel) {
  const CameraModel& k = c.camera;
  double x = 0, y = 0;
  undistort_normalized(k.distortion, (pixel.x() - k.cx) / k.fx, (pixel.y() - k.cy) / k.fy, x, y);
  const Eigen::Vector3d d = c.T_world_cam.linear() * Eigen::Vector3d(x, y, 1);
  const Eigen::Vector3d o = c.T_world_cam.translation();
  if (!(d.z() < -1e-9) || !std::isfinite(x) || !std::isfinite(y))
    return make_error("overhead camera: the ray through the pixel does not reach the floor");
  const double s = -o.z() / d.z();
  return Eigen::Vector2d(o.x() + s * d.x(), o.y() + s * d.y());
}

Eigen::Vector2d parallax_corrected(const OverheadCamera& c, const Eigen::Vector2d& p4, double h) {
  const Eigen::Vector2d C = c.T_world_cam.translation().head<2>();
  const double H = c.T_world_cam.translation().z();
  return C + (1.0 - h / H) * (p4 - C);
}

std::vector<DarkBlob> find_dark_blobs(const ImageRGB8& image, const MarkerDetectOptions& o) {
  const std::uint32_t w = image.width, h = image.height;
  std::vector<std::uint32_t> mask(std::size_t{w} * h, 0);
  for (std::uint32_t v = 0; v < h; ++v) {
    for (std::uint32_t u = 0; u < w; ++u) {
      const std::uint8_t* px = image.at(u, v);
      const int hi = std::max({px[0], px[1], px[2]}), lo = std::min({px[0], px[1], px[2]});
      mask[std::size_t{v} * w + u] = grey_of(px) <= o.max_grey && hi - lo <= o.max_chroma;
    }
  }
  std::uint32_t count = 0;
  const std::vector<std::uint32_t> labels = label_components(mask, w, h, count);
  struct Box {
    std::uint32_t u0 = std::numeric_limits<std::uint32_t>::max(), v0 = u0, u1 = 0, v1 = 0;
    std::size_t n = 0;
    double dark_sum = 0;
  };
  std::vector<Box> boxes(count + 1);
  for (std::uint32_t v = 0; v < h; ++v) {
    for (std::uint32_t u = 0; u < w; ++u) {
      const std::uint32_t l = labels[std::size_t{v} * w + u];
      if (l == 0) continue;
      Box& b = boxes[l];
      b.u0 = std::min(b.u0, u);
      b.v0 = std::min(b.v0, v);
      b.u1 = std::max(b.u1, u);
      b.v1 = std::max(b.v1, v);
      ++b.n;
      b.dark_sum += grey_of(image.at(u, v));
    }
  }
  std::vector<DarkBlob> blobs;
  std::vector<double> ring;
  for (std::uint32_t l = 1; l <= count; ++l) {
    const Box& b = boxes[l];
    if (b.n < o.min_pixels || b.n > o.max_pixels) continue;
    DarkBlob blob;
    blob.pixels = b.n;
    blob.at_border = b.u0 == 0 || b.v0 == 0 || b.u1 + 1 == w || b.v1 + 1 == h;
    // The background: the brighter part of a ring 2..3 px outside the blob's box (the head's
    // top face, not a side face that a tilted view shows beside it); the marker's own level: its
    // mean over the thresholded pixels. Each pixel of the blob grown by one then counts with the
    // fraction of it the marker covers, as the sensor mixed it.
    ring.clear();
    const long u0 = static_cast<long>(b.u0), v0 = static_cast<long>(b.v0);
    const long u1 = static_cast<long>(b.u1), v1 = static_cast<long>(b.v1);
    for (long v = v0 - 3; v <= v1 + 3; ++v) {
      for (long u = u0 - 3; u <= u1 + 3; ++u) {
        if (u < 0 || v < 0 || u >= static_cast<long>(w) || v >= static_cast<long>(h)) continue;
        const bool inner = u >= u0 - 1 && u <= u1 + 1 && v >= v0 - 1 && v <= v1 + 1;
        if (!inner)
          ring.push_back(
              grey_of(image.at(static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v))));
      }
    }
    if (ring.empty()) continue;
    const auto q = ring.begin() + static_cast<std::ptrdiff_t>(ring.size() * 3 / 4);
    std::nth_element(ring.begin(), q, ring.end());
    const double background = *q;
    const double dark = b.dark_sum / static_cast<double>(b.n);
    if (!(background - dark > 20)) continue;  // no contrast: not a marker on a bright head
    double sw = 0, su = 0, sv = 0;
    for (long v = v0 - 1; v <= v1 + 1; ++v) {
      for (long u = u0 - 1; u <= u1 + 1; ++u) {
        if (u < 0 || v < 0 || u >= static_cast<long>(w) || v >= static_cast<long>(h)) continue;
        const auto uu = static_cast<std::uint32_t>(u), vv = static_cast<std::uint32_t>(v);
        // The pixel itself or an 8-neighbour belongs to this blob.
        bool near = false;
        for (long dv = -1; dv <= 1 && !near; ++dv) {
          for (long du = -1; du <= 1 && !near; ++du) {
            const long nu = u + du, nv = v + dv;
            if (nu < 0 || nv < 0 || nu >= static_cast<long>(w) || nv >= static_cast<long>(h))
              continue;
            near = labels[static_cast<std::size_t>(nv) * w + static_cast<std::size_t>(nu)] == l;
          }
        }
        if (!near) continue;
        const double weight =
            std::clamp((background - grey_of(image.at(uu, vv))) / (background - dark), 0.0, 1.0);
        sw += weight;
        su += weight * static_cast<double>(u);
        sv += weight * static_cast<double>(v);
      }
    }
    if (!(sw > 0)) continue;
    blob.pixel = Eigen::Vector2d(su / sw, sv / sw);
    blob.area_px = sw;
    blobs.push_back(blob);
  }
  return blobs;
}

Result<HeadSighting> locate_head(const ImageRGB8& image, const OverheadCamera& camera,
                                 const KinematicChain& chain, double head_height,
                                 const MarkerDetectOptions& o, bool parallax) {
  STEPMAP_TRY(validate(camera));
  if (image.width != camera.camera.width || image.height != camera.camera.height) {
    return make_error("overhead image is " + std::to_string(image.width) + "x" +
                      std::to_string(image.height) + ", the calibration " +
                      std::to_string(camera.camera.width) + "x" +
                      std::to_string(camera.camera.height));
  }
  if (chain.head_markers.size() != 3)
    return make_error("overhead: the robot description has no three head markers");
  if (!(head_height > 0) || !(head_height < camera.T_world_cam.translation().z() - 0.1))
    return make_error("overhead: head height " + std::to_string(head_height) +
                      " m is not between the floor and the camera");
  // The markers' visible faces: all at one height on the level head's top.
  const double marker_height =
      head_height + chain.head_markers[0].centre.z() + chain.marker_thickness / 2;
  const double H = camera.T_world_cam.translation().z();
  const double depth = H - marker_height;
  const double px_area_m2 = (depth / camera.camera.fx) * (depth / camera.camera.fy);

  const std::vector<DarkBlob> blobs = find_dark_blobs(image, o);
  struct Candidate {
    Eigen::Vector2d floor, floor_p4, pixel;  // at the markers' height (eq. 5), and at the floor
    double area_m2 = 0;
    bool at_border = false;
  };
  std::vector<Candidate> candidates;
  std::size_t cut = 0;
  for (const DarkBlob& b : blobs) {
    auto p4 = floor_point(camera, b.pixel);
    if (!p4) continue;
    Candidate c{parallax_corrected(camera, *p4, marker_height), *p4, b.pixel,
                b.area_px * px_area_m2, b.at_border};
    if (c.at_border) {
      ++cut;
      continue;
    }
    candidates.push_back(c);
  }
  const std::size_t n = candidates.size();
  if (n < 3) {
    if (cut > 0)
      return make_error("overhead: a head marker is cut by the image edge (" + std::to_string(n) +
                        " whole marker blobs, " + std::to_string(cut) + " at the border)");
    if (n == 0) return make_error("overhead: no head markers in the image (no dark blob)");
    return make_error("overhead: only " + std::to_string(n) +
                      " dark blob(s) where the head has three markers");
  }
  if (n > 40) return make_error("overhead: " + std::to_string(n) + " dark blobs; too cluttered");

  std::array<Eigen::Vector2d, 3> model;
  std::array<double, 3> model_area{};
  for (std::size_t k = 0; k < 3; ++k) {
    model[k] = chain.head_markers[k].centre.head<2>();
    model_area[k] = chain.head_markers[k].size.x() * chain.head_markers[k].size.y();
  }
  struct Match {
    std::array<std::size_t, 3> index{};
    Fit2D fit;
    double cost = std::numeric_limits<double>::infinity();
  };
  Match best, second;  // second: the best over a different set of blobs
  double worst_area_of_best_layout = 0;
  double best_layout_rms = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = 0; b < n; ++b) {
      for (std::size_t c = 0; c < n; ++c) {
        if (a == b || b == c || a == c) continue;
        const std::array<std::size_t, 3> index{a, b, c};
        const std::array<Eigen::Vector2d, 3> observed{candidates[a].floor, candidates[b].floor,
                                                      candidates[c].floor};
        const Fit2D fit = fit_2d(model, observed);
        double area_error = 0;
        for (std::size_t k = 0; k < 3; ++k) {
          area_error =
              std::max(area_error, std::abs(candidates[index[k]].area_m2 / model_area[k] - 1));
        }
        if (fit.rms < best_layout_rms) {
          best_layout_rms = fit.rms;
          worst_area_of_best_layout = area_error;
        }
        if (fit.rms > o.max_layout_rms_m || area_error > o.max_area_error) continue;
        // Position residual in units of its bound, area error in units of its own.
        const double cost = fit.rms / o.max_layout_rms_m + area_error / o.max_area_error;
        Match m{index, fit, cost};
        auto same_set = [](const Match& x, const Match& y) {
          std::array<std::size_t, 3> p = x.index, q = y.index;
          std::sort(p.begin(), p.end());
          std::sort(q.begin(), q.end());
          return p == q;
        };
        if (cost < best.cost) {
          if (std::isfinite(best.cost) && !same_set(best, m)) second = best;
          best = m;
        } else if (cost < second.cost && !same_set(best, m)) {
          second = m;
        }
      }
    }
  }
  if (!std::isfinite(best.cost)) {
    return make_error("overhead: " + std::to_string(n) +
                      " dark blobs, none three of which match the head's marker layout (best: " +
                      std::to_string(best_layout_rms * 1000) + " mm RMS, area off by " +
                      std::to_string(static_cast<int>(100 * worst_area_of_best_layout)) + " %)");
  }
  if (std::isfinite(second.cost)) {
    const double dx = (best.fit.t - second.fit.t).norm();
    if (dx > 0.01 || std::abs(wrap(best.fit.yaw - second.fit.yaw)) > 0.1) {
      return make_error("overhead: two sets of dark blobs match the head's markers; ambiguous");
    }
  }
  HeadSighting s;
  for (std::size_t k = 0; k < 3; ++k) {
    s.pixel[k] = candidates[best.index[k]].pixel;
    s.floor[k] = candidates[best.index[k]].floor;
  }
  if (!parallax) {
    // The naive estimate (no eq. 5): the same markers, taken where their rays meet the floor.
    for (std::size_t k = 0; k < 3; ++k) s.floor[k] = candidates[best.index[k]].floor_p4;
    best.fit = fit_2d(model, s.floor);
  }
  s.x = best.fit.t.x();
  s.y = best.fit.t.y();
  s.yaw = wrap(best.fit.yaw);
  s.layout_rms_m = best.fit.rms;
  s.dark_blobs = blobs.size();
  return s;
}

double head_height_over_support(const KinematicChain& chain, const LegAngles& support_leg,
                                bool left_support) {
  const LegFrames f = leg_forward(chain, left_support, support_leg);
  return -f.sole.translation().z() + chain.pelvis_to_head.z();
}

Result<std::array<LegAngles, 2>> standing_posture(const KinematicChain& chain,
                                                  double stance_width) {
  std::array<LegAngles, 2> q{};
  for (const bool left : {true, false}) {
    const Pose sole = upright_pose(0, (left ? 0.5 : -0.5) * stance_width, -chain.pelvis_height, 0);
    auto angles = leg_inverse(chain, left, sole);
    if (!angles) return angles.error();
    q[left ? 0 : 1] = *angles;
  }
  return q;
}

FootPoses feet_from_head(const KinematicChain& chain, const Pose& T_world_head,
                         const LegAngles& left, const LegAngles& right) {
  const Pose T_world_pelvis = T_world_head * pelvis_to_head(chain).inverse();
  return {T_world_pelvis * leg_forward(chain, true, left).sole,
          T_world_pelvis * leg_forward(chain, false, right).sole};
}

std::vector<ColourClass> overhead_colour_classes() {
  ColourClass target{"target", {0, 0, 170}, {255, 255, 255}, {210, 30, 30}};
  ColourClass obstacle{"obstacle", {0, 150, 0}, {255, 255, 125}, {30, 60, 200}};
  return {target, obstacle};
}

Result<ObjectSighting> locate_colour_object(const ImageRGB8& image, const OverheadCamera& camera,
                                            const ColourClass& colour, double height,
                                            std::size_t min_pixels) {
  STEPMAP_TRY(validate(camera));
  if (image.width != camera.camera.width || image.height != camera.camera.height)
    return make_error("overhead image size differs from the calibration's");
  const double H = camera.T_world_cam.translation().z();
  if (!(height >= 0 && height < H - 0.1))
    return make_error("overhead: object height " + std::to_string(height) +
                      " m is not below the camera");
  const std::uint32_t w = image.width, h = image.height;
  std::vector<std::uint32_t> mask(std::size_t{w} * h);
  for (std::uint32_t v = 0; v < h; ++v) {
    for (std::uint32_t u = 0; u < w; ++u) {
      const std::uint8_t* px = image.at(u, v);
      mask[std::size_t{v} * w + u] = colour.contains(rgb_to_yuv(px[0], px[1], px[2]));
    }
  }
  std::uint32_t count = 0;
  const std::vector<std::uint32_t> labels = label_components(mask, w, h, count);
  std::vector<std::size_t> n(count + 1, 0);
  std::vector<double> su(count + 1, 0), sv(count + 1, 0);
  for (std::uint32_t v = 0; v < h; ++v) {
    for (std::uint32_t u = 0; u < w; ++u) {
      const std::uint32_t l = labels[std::size_t{v} * w + u];
      if (l == 0) continue;
      ++n[l];
      su[l] += u;
      sv[l] += v;
    }
  }
  std::uint32_t best = 0;
  for (std::uint32_t l = 1; l <= count; ++l) {
    if (n[l] > n[best]) best = l;
  }
  if (best == 0 || n[best] < min_pixels) {
    return make_error("overhead: no " + colour.name + " in the image (largest blob " +
                      std::to_string(best == 0 ? 0 : n[best]) + " px, at least " +
                      std::to_string(min_pixels) + " needed)");
  }
  ObjectSighting s;
  s.pixels = n[best];
  s.pixel = Eigen::Vector2d(su[best] / static_cast<double>(n[best]),
                            sv[best] / static_cast<double>(n[best]));
  auto p4 = floor_point(camera, s.pixel);
  if (!p4) return p4.error();
  s.floor = parallax_corrected(camera, *p4, height);
  const double depth = H - height;
  s.area_m2 =
      static_cast<double>(s.pixels) * (depth / camera.camera.fx) * (depth / camera.camera.fy);
  return s;
}

Result<StanceEstimate> localize_stance(const ImageRGB8& image, const OverheadCamera& camera,
                                       const KinematicChain& chain,
                                       const std::array<LegAngles, 2>& legs, bool left_support,
                                       const StanceOptions& options) {
  for (const LegAngles& leg : legs) {
    for (double q : leg) {
      if (!std::isfinite(q) || std::abs(q) > chain.joint_limit)
        return make_error("overhead: a joint angle is not finite or beyond the joint limit");
    }
  }
  StanceEstimate e;
  e.left_support = left_support;
  e.head_height = head_height_over_support(chain, legs[left_support ? 0 : 1], left_support);
  auto sighting =
      locate_head(image, camera, chain, e.head_height, options.markers, options.parallax);
  if (!sighting) return sighting.error();
  e.sighting = *sighting;
  e.T_world_head = upright_pose(sighting->x, sighting->y, e.head_height, sighting->yaw);
  e.feet = feet_from_head(chain, e.T_world_head, legs[0], legs[1]);
  if (options.correction)
    e.feet = apply_correction(*options.correction, left_support, e.T_world_head, e.feet);
  return e;
}

Result<FootCorrection> fit_foot_correction(const std::vector<CorrectionSample>& samples) {
  FootCorrection c;
  for (auto& support : c.offset) {
    for (auto& o : support) o.setZero();  // Eigen leaves value-initialized vectors unset
  }
  for (const CorrectionSample& s : samples) {
    const std::size_t support = s.left_support ? 0 : 1;
    const Eigen::Matrix2d R_head_world =
        Eigen::Rotation2Dd(yaw_of(s.T_world_head)).toRotationMatrix().transpose();
    const std::array<std::pair<const Pose*, const Pose*>, 2> feet{
        std::pair{&s.estimate.left, &s.truth.left}, std::pair{&s.estimate.right, &s.truth.right}};
    for (std::size_t f = 0; f < 2; ++f) {
      const Eigen::Vector2d d =
          R_head_world * (feet[f].second->translation() - feet[f].first->translation()).head<2>();
      const double dyaw = wrap(yaw_of(*feet[f].second) - yaw_of(*feet[f].first));
      c.offset[support][f] += Eigen::Vector3d(d.x(), d.y(), dyaw);
    }
    ++c.trials[support];
  }
  for (std::size_t support = 0; support < 2; ++support) {
    if (c.trials[support] < 3) {
      return make_error(std::string("foot correction: ") + (support == 0 ? "left" : "right") +
                        "-support trials: " + std::to_string(c.trials[support]) +
                        " (at least 3 are needed)");
    }
    for (auto& o : c.offset[support]) o /= static_cast<double>(c.trials[support]);
  }
  return c;
}

FootPoses apply_correction(const FootCorrection& c, bool left_support, const Pose& T_world_head,
                           const FootPoses& feet) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(yaw_of(T_world_head), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  FootPoses out = feet;
  Pose* poses[2] = {&out.left, &out.right};
  for (std::size_t f = 0; f < 2; ++f) {
    const Eigen::Vector3d& o = c.offset[left_support ? 0 : 1][f];
    poses[f]->translation() += R * Eigen::Vector3d(o.x(), o.y(), 0);
    poses[f]->linear() =
        Eigen::AngleAxisd(o.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix() * poses[f]->linear();
  }
  return out;
}

Status write_foot_correction(const std::string& path, const FootCorrection& c) {
  std::ostringstream out;
  out << "# stepmap foot correction: per support foot, each foot's offset in the head frame\n"
         "# [dx m, dy m, dyaw rad] from the leg chain's estimate to the truth, over calibration\n"
         "# trials (localize/overhead.h)\n";
  out.precision(9);
  const char* support_names[2] = {"left_support", "right_support"};
  for (std::size_t s = 0; s < 2; ++s) {
    out << support_names[s] << ":\n  trials: " << c.trials[s] << "\n";
    for (std::size_t f = 0; f < 2; ++f) {
      const Eigen::Vector3d& o = c.offset[s][f];
      out << "  " << (f == 0 ? "left_foot" : "right_foot") << ": [" << o.x() << ", " << o.y()
          << ", " << o.z() << "]\n";
    }
  }
  return write_text_atomically(path, out.str());
}

Result<FootCorrection> read_foot_correction(const std::string& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    FootCorrection c;
    const char* support_names[2] = {"left_support", "right_support"};
    for (std::size_t s = 0; s < 2; ++s) {
      const YAML::Node n = root[support_names[s]];
      if (!n || !n.IsMap()) return make_error(path + ": no " + support_names[s]);
      c.trials[s] = n["trials"] ? n["trials"].as<std::size_t>() : 0;
      for (std::size_t f = 0; f < 2; ++f) {
        const char* foot = f == 0 ? "left_foot" : "right_foot";
        const YAML::Node v = n[foot];
        if (!v || !v.IsSequence() || v.size() != 3)
          return make_error(path + ": " + support_names[s] + "." + foot +
                            " must be [dx, dy, dyaw]");
        c.offset[s][f] = Eigen::Vector3d(v[0].as<double>(), v[1].as<double>(), v[2].as<double>());
        if (!c.offset[s][f].allFinite() || c.offset[s][f].head<2>().norm() > 0.1)
          return make_error(path + ": " + support_names[s] + "." + foot +
                            " is not a plausible correction (over 10 cm, or not finite)");
      }
    }
    return c;
  } catch (const YAML::Exception& e) {
    return make_error(path + ": " + e.what());
  }
}

}  // namespace stepmap::localize
