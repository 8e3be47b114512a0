find_package(benchmark REQUIRED)
add_executable(stepmap_bench bench_main.cpp bench_common.cpp bench_warp.cpp bench_planner.cpp bench_sim.cpp bench_depth.cpp bench_camera.cpp bench_overhead.cpp bench_demo.cpp
                             warp_scene.cpp)
target_link_libraries(stepmap_bench PRIVATE stepmap_app stepmap_kernels stepmap_reference stepmap_sim stepmap_planner stepmap_localize
                      benchmark::benchmark opencv_core opencv_imgproc opencv_calib3d)
set(STEPMAP_TEST_DATA "${PROJECT_SOURCE_DIR}/tests/data")
target_compile_definitions(stepmap_bench PRIVATE STEPMAP_TEST_DATA="${STEPMAP_TEST_DATA}")
