// Footstep planning for Python: plan() on an occupancy grid and/or a height map given as NumPy
// arrays with their Grid, through the planner's view of the maps (loop::make_planner_view:
// unknown cells as free floor by default, obstacles grown by a margin, the robot's soles freed),
// planner::Terrain::create and planner::FootstepPlanner; the robot models (Robot, load_robot).
//
// Guarantees: the arrays are checked (dtype, shape of the grid, layout; ValueError) and copied
// into the planner's own maps, so the caller's arrays are never changed or kept; the library's
// refusals (options, maps, a goal off the map) raise stepmap.Error. The search runs without the
// GIL. An unreachable goal is not an exception: the result says status 'no plan' and why.
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/loop/planner_view.h"
#include "stepmap/planner/planner.h"

namespace stepmap::python {

using planner::Foot;
using planner::FootPose;
using planner::Footstep;
using planner::PlanResult;
using planner::Stance;

RobotModel robot_from(py::handle robot) {
  if (py::isinstance<RobotModel>(robot)) return robot.cast<RobotModel>();
  if (py::isinstance<py::str>(robot) || PyObject_HasAttrString(robot.ptr(), "__fspath__"))
    return unwrap(load_robot(robot.cast<Path>().string()));
  bad_argument("robot: expected a preset name, a YAML path or a Robot, got " + type_name(robot));
}

namespace {

double finite_number(py::handle v, const std::string& name) {
  if (!PyNumber_Check(v.ptr()) || py::isinstance<py::bool_>(v))
    bad_argument(name + ": expected a number, got " + type_name(v));
  const double d = py::reinterpret_borrow<py::object>(v).cast<double>();
  if (!std::isfinite(d)) bad_argument(name + ": must be finite");
  return d;
}

// (x, y, theta) of the stance's midpoint, or (x, y, theta, 'left'|'right') naming the support.
Stance stance_of(py::handle obj, const std::string& name, double stance_width) {
  if (py::isinstance<py::str>(obj) || !PySequence_Check(obj.ptr()) ||
      (py::len(obj) != 3 && py::len(obj) != 4))
    bad_argument(name + ": expected (x, y, theta) or (x, y, theta, 'left'|'right')");
  const auto seq = py::reinterpret_borrow<py::sequence>(obj);
  const py::object x = seq[0], y = seq[1], theta = seq[2];
  Foot support = Foot::Left;
  if (seq.size() == 4) {
    const py::object side = seq[3];
    const std::string s = py::isinstance<py::str>(side) ? side.cast<std::string>() : "";
    if (s != "left" && s != "right") bad_argument(name + ": the support foot is 'left' or 'right'");
    support = s == "left" ? Foot::Left : Foot::Right;
  }
  return planner::stance_at(finite_number(x, name + " x"), finite_number(y, name + " y"),
                            finite_number(theta, name + " theta"), support, stance_width);
}

struct PlanMaps {
  OccupancyGrid occupancy;
  std::optional<HeightMap> heights;
};

PlanMaps maps_of(py::handle occupancy, py::handle heights, const std::optional<GridSpec>& grid) {
  if (occupancy.is_none() && heights.is_none())
    bad_argument("plan: give occupancy, heights or both");
  if (!grid) bad_argument("grid: the maps' Grid is needed with their arrays");
  PlanMaps maps;
  const Shape shape = grid_shape(*grid);
  if (!occupancy.is_none()) {
    const auto a = checked_array<std::int8_t>(occupancy, shape, "occupancy", "grid.shape");
    maps.occupancy = OccupancyGrid::filled(*grid, kOccFree);
    std::memcpy(maps.occupancy.cells.data(), a.data(), maps.occupancy.cells.size());
  } else {  // heights alone: the floor is free where the heights let a foot stand
    maps.occupancy = OccupancyGrid::filled(*grid, kOccFree);
  }
  if (!heights.is_none()) {
    const auto a = checked_array<float>(heights, shape, "heights", "grid.shape");
    maps.heights = HeightMap::filled(*grid, 0.0f);
    std::memcpy(maps.heights->height.data(), a.data(), maps.heights->height.size() * 4);
  }
  return maps;
}

struct ViewArgs {
  bool unknown_is_free = true;
  double margin = 0, tall_m = std::numeric_limits<double>::infinity();
  bool flat_obstacles = false;
};

// The view of the maps at the margin, the terrain on it, the planner, the goal, the plan.
PlanResult run_plan(const PlanMaps& maps, const RobotModel& robot,
                    const planner::PlannerOptions& options, const ViewArgs& v, const Stance& start,
                    const Stance& goal) {
  loop::PlannerViewSettings settings;
  settings.unknown_is_free = v.unknown_is_free;
  settings.tall_m = v.tall_m;
  settings.margins = {v.margin};
  settings.flat_obstacles = v.flat_obstacles;
  loop::Soles soles;
  soles.pose = {start.left, start.right};
  soles.z = {start.left_z, start.right_z};
  OccupancyGrid view_occupancy;
  HeightMap view_heights;
  check(loop::make_planner_view(settings, robot, options, maps.occupancy,
                                maps.heights ? &*maps.heights : nullptr, soles, v.margin,
                                view_occupancy, view_heights));
  std::optional<HeightMap> terrain_heights;
  if (maps.heights) terrain_heights = std::move(view_heights);
  auto terrain = unwrap(planner::Terrain::create(std::move(view_occupancy),
                                                 std::move(terrain_heights), v.flat_obstacles));
  auto fp = unwrap(planner::FootstepPlanner::create(robot, std::move(terrain), options));
  check(fp.set_goal(goal));
  return fp.plan(start);
}

py::object plan(py::handle start, py::handle goal, py::handle occupancy, py::handle heights,
                std::optional<GridSpec> grid, py::handle robot_arg, double epsilon, bool anytime,
                double deadline_s, std::size_t max_expansions, std::size_t max_states,
                double goal_tolerance_xy, double goal_tolerance_theta, bool heading_heuristic,
                bool free_space_heuristic, bool unknown_is_free, double margin, double tall_m,
                bool flat_obstacles) {
  const RobotModel robot = robot_from(robot_arg);
  const Stance s = stance_of(start, "start", robot.stance_width);
  const Stance g = stance_of(goal, "goal", robot.stance_width);
  const PlanMaps maps = maps_of(occupancy, heights, grid);
  if (!(margin >= 0) || !std::isfinite(margin)) bad_argument("margin: must be finite and >= 0");
  if (!(deadline_s > 0)) bad_argument("deadline_s: must be > 0 (inf: none)");
  if (std::isnan(tall_m)) bad_argument("tall_m: must be a number (inf: off)");
  planner::PlannerOptions o;
  o.epsilon = epsilon;
  o.anytime = anytime;
  o.deadline_s = deadline_s;
  o.max_expansions = max_expansions;
  o.max_states = max_states;
  o.goal_tolerance_xy = goal_tolerance_xy;
  o.goal_tolerance_theta = goal_tolerance_theta;
  o.heading_heuristic = heading_heuristic;
  o.free_space_heuristic = free_space_heuristic;
  const ViewArgs v{unknown_is_free, margin, tall_m, flat_obstacles};
  auto result = [&] {
    py::gil_scoped_release release;
    return run_plan(maps, robot, o, v, s, g);
  }();
  return py::cast(std::move(result));
}

py::tuple foot_tuple(const FootPose& p) {
  return py::make_tuple(p.x, p.y, p.theta);
}

void bind_types(py::module_& m) {
  py::class_<RobotModel>(m, "Robot", "What the planner knows of a biped (load_robot).")
      .def_readonly("name", &RobotModel::name)
      .def_readonly("foot_length", &RobotModel::foot_length)
      .def_readonly("foot_width", &RobotModel::foot_width)
      .def_readonly("stance_width", &RobotModel::stance_width)
      .def_readonly("step_over_height", &RobotModel::step_over_height)
      .def_readonly("max_step_up", &RobotModel::max_step_up)
      .def_readonly("max_step_down", &RobotModel::max_step_down)
      .def_readonly("max_foothold_spread", &RobotModel::max_foothold_spread)
      .def_readonly("step_cycle_s", &RobotModel::step_cycle_s)
      .def_property_readonly(
          "steps",
          [](const RobotModel& r) {
            py::list out;
            for (const auto& s : r.steps) out.append(py::make_tuple(s.dx, s.dy, s.dtheta));
            return out;
          },
          "the step library for left support: (dx, dy, dtheta) of the swing foot")
      .def("__repr__", [](const RobotModel& r) { return "Robot('" + r.name + "')"; });
  py::class_<Footstep>(m, "Footstep", "A foot placed: its sole centre (x, y), heading, height.")
      .def_property_readonly("foot", [](const Footstep& f) { return planner::to_string(f.foot); })
      .def_property_readonly("x", [](const Footstep& f) { return f.pose.x; })
      .def_property_readonly("y", [](const Footstep& f) { return f.pose.y; })
      .def_property_readonly("theta", [](const Footstep& f) { return f.pose.theta; })
      .def_readonly("z", &Footstep::z)
      .def(
          "astuple",
          [](const Footstep& f) {
            return py::make_tuple(planner::to_string(f.foot), f.pose.x, f.pose.y, f.pose.theta);
          },
          "(foot, x, y, theta)")
      .def("__repr__", [](const Footstep& f) {
        return std::string("Footstep(") + planner::to_string(f.foot) + ", " +
               std::to_string(f.pose.x) + ", " + std::to_string(f.pose.y) + ", " +
               std::to_string(f.pose.theta) + ")";
      });
  py::class_<Stance>(m, "Stance", "Both feet (x, y, theta) and the support foot.")
      .def_property_readonly("support",
                             [](const Stance& s) { return planner::to_string(s.support); })
      .def_property_readonly("left", [](const Stance& s) { return foot_tuple(s.left); })
      .def_property_readonly("right", [](const Stance& s) { return foot_tuple(s.right); })
      .def_readonly("left_z", &Stance::left_z)
      .def_readonly("right_z", &Stance::right_z);
  py::class_<PlanResult>(m, "PlanResult", "A plan: the footsteps after the start stance.")
      .def_property_readonly(
          "status", [](const PlanResult& r) { return planner::to_string(r.status); },
          "'found', 'partial' (deadline or budget met) or 'no plan'")
      .def_property_readonly(
          "found", [](const PlanResult& r) { return r.status == planner::PlanStatus::Found; })
      .def_readonly("reason", &PlanResult::reason)
      .def_readonly("start", &PlanResult::start)
      .def_readonly("steps", &PlanResult::steps)
      .def_readonly("cost", &PlanResult::cost)
      .def_readonly("bound", &PlanResult::bound, "cost <= bound * the optimal cost")
      .def_readonly("expansions", &PlanResult::expansions)
      .def_readonly("states", &PlanResult::states)
      .def_readonly("time_s", &PlanResult::time_s)
      .def_readonly("deadline_hit", &PlanResult::deadline_hit)
      .def("__len__", [](const PlanResult& r) { return r.steps.size(); })
      .def("__repr__", [](const PlanResult& r) {
        return std::string("PlanResult(") + planner::to_string(r.status) + ", " +
               std::to_string(r.steps.size()) + " steps, cost " + std::to_string(r.cost) + ")";
      });
}

}  // namespace

void bind_planner(py::module_& m) {
  bind_types(m);
  m.def(
      "load_robot", [](const std::string& name) { return unwrap(load_robot(name)); },
      py::arg("name_or_path"), "A preset ('hrp2', 'nao') or a robot YAML -> Robot.");
  const double inf = std::numeric_limits<double>::infinity();
  m.def("plan", &plan, py::arg("start"), py::arg("goal"), py::arg("occupancy") = py::none(),
        py::arg("heights") = py::none(), py::arg("grid") = py::none(), py::arg("robot") = "hrp2",
        py::arg("epsilon") = 1.0, py::arg("anytime") = false, py::arg("deadline_s") = inf,
        py::arg("max_expansions") = 0, py::arg("max_states") = 4'000'000,
        py::arg("goal_tolerance_xy") = 0.05, py::arg("goal_tolerance_theta") = 0.175,
        py::arg("heading_heuristic") = false, py::arg("free_space_heuristic") = false,
        py::arg("unknown_is_free") = true, py::arg("margin") = 0.0, py::arg("tall_m") = inf,
        py::arg("flat_obstacles") = false,
        "Plans footsteps from `start` to `goal`, each (x, y, theta[, 'left'|'right']): the "
        "stance's midpoint, heading and support foot (left by default).\n"
        "  occupancy: int8 grid.shape (0 free .. 100 occupied, -1 unknown); heights: float32 "
        "grid.shape metres (NaN unknown); one or both, on `grid`\n"
        "  robot: a preset name, a YAML path or a Robot\n"
        "  epsilon, anytime, deadline_s, max_expansions (0: none), max_states, goal tolerances, "
        "heuristics: the planner's options\n"
        "  unknown_is_free, margin (obstacles grown by it, m), tall_m (heights above it are "
        "obstacles), flat_obstacles: the planner's view of the maps\n"
        "-> PlanResult (status, steps: [Footstep], cost, bound, ...). ValueError for malformed "
        "arguments, stepmap.Error when the library refuses the maps, options or goal.");
}

}  // namespace stepmap::python
