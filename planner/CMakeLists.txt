# Footstep planning on the CPU. Uses core/ only.
add_library(stepmap_planner distance_field.cpp foothold_cache.cpp heuristic.cpp joystick.cpp lattice.cpp replan.cpp heading_field.cpp footstep.cpp free_space_cost.cpp geometry.cpp planner.cpp terrain.cpp plan_io.cpp
            terrain_features.cpp)
target_link_libraries(stepmap_planner PUBLIC stepmap_core PRIVATE nlohmann_json::nlohmann_json opencv_core
                      opencv_imgproc opencv_imgcodecs)
target_compile_options(stepmap_planner PRIVATE ${STEPMAP_NO_INTERPOSITION})
