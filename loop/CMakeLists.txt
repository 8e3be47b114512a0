# The closed loop of both papers over any perception, goal and stepper: the planner's view of the
# maps, replanning at every stance change, and the run's log. Knows no simulator.
add_library(stepmap_loop closed_loop.cpp planner_view.cpp run_log.cpp)
target_link_libraries(stepmap_loop PUBLIC stepmap_planner stepmap_core nlohmann_json::nlohmann_json)
