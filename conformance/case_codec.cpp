#include "stepmap/conformance/case_codec.h"

#include <cmath>

#include "stepmap/core/file_checks.h"

namespace stepmap::conformance {

namespace {
bool all_finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}
}  // namespace

void put_camera(CaseFile& file, const std::string& name, const CameraModel& c) {
  const Distortion& d = c.distortion;
  file.numbers[name] = {double(c.width),
                        double(c.height),
                        c.fx,
                        c.fy,
                        c.cx,
                        c.cy,
                        d.k1,
                        d.k2,
                        d.p1,
                        d.p2,
                        d.k3,
                        d.k4,
                        d.k5,
                        d.k6};
}

Result<CameraModel> get_camera(const CaseFile& file, const std::string& name) {
  auto v = file.number_list(name, 14);
  if (!v) return v.error();
  const auto& n = *v;
  if (!all_finite(n)) return make_error("parameter '" + name + "': a value is not finite");
  const auto w = integer_in_range<std::uint32_t>(n[0]), h = integer_in_range<std::uint32_t>(n[1]);
  if (!w || !h) return make_error("parameter '" + name + "': the image size is not whole");
  CameraModel c;
  c.width = *w;
  c.height = *h;
  c.fx = n[2];
  c.fy = n[3];
  c.cx = n[4];
  c.cy = n[5];
  c.distortion = Distortion{n[6], n[7], n[8], n[9], n[10], n[11], n[12], n[13]};
  if (Status s = validate(c); !s.ok())
    return make_error("parameter '" + name + "': " + s.message());
  return c;
}

void put_pose(CaseFile& file, const std::string& name, const Pose& pose) {
  std::vector<double> v(16);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v[std::size_t(r * 4 + c)] = pose.matrix()(r, c);
  file.numbers[name] = v;
}

Result<Pose> get_pose(const CaseFile& file, const std::string& name) {
  auto v = file.number_list(name, 16);
  if (!v) return v.error();
  if (!all_finite(*v)) return make_error("parameter '" + name + "': a value is not finite");
  Pose pose = Pose::Identity();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = (*v)[std::size_t(r * 4 + c)];
  return pose;
}

void put_grid(CaseFile& file, const std::string& name, const GridSpec& g) {
  file.numbers[name] = {g.x0, g.y0, g.resolution, double(g.width), double(g.height)};
}

Result<GridSpec> get_grid(const CaseFile& file, const std::string& name) {
  auto v = file.number_list(name, 5);
  if (!v) return v.error();
  const auto& n = *v;
  const auto w = integer_in_range<std::uint32_t>(n[3]), h = integer_in_range<std::uint32_t>(n[4]);
  if (!w || !h) return make_error("parameter '" + name + "': the grid size is not whole");
  const GridSpec g{n[0], n[1], n[2], *w, *h};
  if (Status s = validate(g); !s.ok())
    return make_error("parameter '" + name + "': " + s.message());
  if (g.cell_count() > kMaxCaseCells)
    return make_error("parameter '" + name + "': more than " + std::to_string(kMaxCaseCells) +
                      " cells");
  return g;
}

void put_boxes(CaseFile& file, const std::string& name, const std::vector<BodyBox>& boxes) {
  std::vector<double> v;
  for (const BodyBox& b : boxes) {
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) v.push_back(b.T_world_box.matrix()(r, c));
    v.insert(v.end(), {b.size.x(), b.size.y(), b.size.z(), b.marker ? 1.0 : 0.0});
  }
  file.numbers[name] = v;
}

Result<std::vector<BodyBox>> get_boxes(const CaseFile& file, const std::string& name) {
  auto v = file.number_list(name);
  if (!v) return v.error();
  if (v->size() % 20 != 0 || v->size() / 20 > kMaxBoxes || !all_finite(*v))
    return make_error("parameter '" + name + "': not a list of up to " + std::to_string(kMaxBoxes) +
                      " boxes of 20 finite numbers");
  std::vector<BodyBox> boxes(v->size() / 20);
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    const double* n = v->data() + b * 20;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) boxes[b].T_world_box.matrix()(r, c) = n[r * 4 + c];
    boxes[b].size = Eigen::Vector3d(n[16], n[17], n[18]);
    boxes[b].marker = n[19] != 0;
  }
  return boxes;
}

Result<std::uint32_t> get_count(const CaseFile& file, const std::string& name, std::uint32_t lo,
                                std::uint32_t hi) {
  auto v = file.number(name);
  if (!v) return v.error();
  const auto n = integer_in_range<std::uint32_t>(*v);
  if (!n || *n < lo || *n > hi)
    return make_error("parameter '" + name + "' must be a whole number in [" + std::to_string(lo) +
                      ", " + std::to_string(hi) + "]");
  return *n;
}

}  // namespace stepmap::conformance
