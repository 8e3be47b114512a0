#include "stepmap/planner/footstep.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace stepmap::planner {

double wrap_angle(double a) {
  // Most angles are in range already, and std::remainder is a tenth of the search's time when
  // called for all of them; for |a| <= pi it returns a itself, so the shortcut changes nothing.
  if (a >= -M_PI && a <= M_PI) return a;
  // One turn off, as a difference of two angles in range is: subtracting the turn is exact there
  // (Sterbenz), so this is std::remainder's result, bit for bit.
  if (a > M_PI && a < 3 * M_PI) return a - 2.0 * M_PI;
  if (a < -M_PI && a > -3 * M_PI) return a + 2.0 * M_PI;
  return std::remainder(a, 2.0 * M_PI);
}

Stance stance_after(const Stance& start, std::span<const Footstep> steps) {
  Stance s = start;
  for (const Footstep& step : steps) take_step(s, step);
  return s;
}

Stance stance_at(double x, double y, double theta, Foot support, double stance_width) {
  Stance s;
  s.support = support;
  const double lx = -std::sin(theta) * stance_width / 2, ly = std::cos(theta) * stance_width / 2;
  s.left = {x + lx, y + ly, wrap_angle(theta)};
  s.right = {x - lx, y - ly, wrap_angle(theta)};
  return s;
}

Result<Stance> parse_stance(std::string_view text, double stance_width) {
  std::vector<std::string> parts;
  std::stringstream in{std::string(text)};
  std::string part;
  while (std::getline(in, part, ',')) parts.push_back(part);
  if (parts.size() != 3 && parts.size() != 4) {
    return make_error("stance '" + std::string(text) + "': expected x,y,theta[,left|right]");
  }
  double v[3];
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(parts[i].c_str(), &end);
    if (parts[i].empty() || *end != '\0' || !std::isfinite(v[i])) {
      return make_error("stance '" + std::string(text) + "': '" + parts[i] + "' is not a number");
    }
  }
  Foot support = Foot::Left;
  if (parts.size() == 4) {
    if (parts[3] == "right") {
      support = Foot::Right;
    } else if (parts[3] != "left") {
      return make_error("stance '" + std::string(text) + "': support must be 'left' or 'right'");
    }
  }
  return stance_at(v[0], v[1], v[2], support, stance_width);
}

FootPose apply_step(const FootPose& support, Foot support_side, const StepDelta& step) {
  return apply_step(support, support_side, step, std::cos(support.theta), std::sin(support.theta));
}

FootPose apply_step(const FootPose& support, Foot support_side, const StepDelta& step, double c,
                    double s) {
  const double dy = support_side == Foot::Left ? step.dy : -step.dy;
  const double dt = support_side == Foot::Left ? step.dtheta : -step.dtheta;
  return {support.x + c * step.dx - s * dy, support.y + s * step.dx + c * dy,
          wrap_angle(support.theta + dt)};
}

}  // namespace stepmap::planner
