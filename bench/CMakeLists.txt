find_package(benchmark REQUIRED)
add_executable(stepmap_bench bench_main.cpp bench_common.cpp bench_warp.cpp bench_planner.cpp bench_sim.cpp bench_depth.cpp bench_camera.cpp bench_overhead.cpp bench_demo.cpp bench_device.cpp
                             warp_scene.cpp)
target_link_libraries(stepmap_bench PRIVATE stepmap_app stepmap_kernels stepmap_reference stepmap_sim stepmap_planner stepmap_localize
                      benchmark::benchmark opencv_core opencv_imgproc opencv_calib3d)
set(STEPMAP_TEST_DATA "${PROJECT_SOURCE_DIR}/tests/data")
target_compile_definitions(stepmap_bench PRIVATE STEPMAP_TEST_DATA="${STEPMAP_TEST_DATA}")

# The soak run of docs/PERFORMANCE.md ("Soak"): a long mapping run that prints resident memory,
# open files and live Vulkan objects as it goes. A tool, not a test.
add_executable(stepmap_soak_mapping soak_mapping.cpp)
target_link_libraries(stepmap_soak_mapping PRIVATE stepmap_mapping stepmap_localize stepmap_core)
