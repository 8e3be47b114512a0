# Synthetic sensor data with exact truth. The analytic floor renderer needs no ray caster; the
# Embree scenes join this library and stay the only Embree dependency of the project.
add_library(stepmap_sim floor_scene.cpp calibration_target.cpp)
find_package(Threads REQUIRED)
target_link_libraries(stepmap_sim PUBLIC stepmap_core PRIVATE Threads::Threads)
