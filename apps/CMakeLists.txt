add_executable(stepmap main.cpp demo_warp.cpp devices.cpp plan.cpp)
target_link_libraries(stepmap PRIVATE stepmap_kernels stepmap_reference stepmap_sim stepmap_planner
                      CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog)
