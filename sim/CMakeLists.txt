# Synthetic sensor data with exact truth. sim/ is the project's only Embree user.
find_package(embree 3 REQUIRED)
find_package(Threads REQUIRED)
add_library(stepmap_sim floor_scene.cpp calibration_target.cpp scene.cpp default_scenes.cpp tracer.cpp
            sensors.cpp walk.cpp experimenter.cpp mocap_sim.cpp recorder.cpp parallel.cpp overhead_trials.cpp)
target_link_libraries(stepmap_sim PUBLIC stepmap_core PRIVATE embree yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
