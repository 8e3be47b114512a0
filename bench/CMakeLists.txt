find_package(benchmark REQUIRED)
add_executable(stepmap_bench bench_main.cpp bench_common.cpp bench_warp.cpp warp_scene.cpp)
target_link_libraries(stepmap_bench PRIVATE stepmap_kernels stepmap_reference stepmap_sim
                      benchmark::benchmark opencv_core opencv_imgproc opencv_calib3d)
