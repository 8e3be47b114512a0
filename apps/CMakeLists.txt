# The command-line program. Its commands live in a library so that the benchmarks can run the
# closed loop (demo/step/<backend>) exactly as `stepmap demo` does.
add_library(stepmap_app STATIC calibrate.cpp calibrate_floor.cpp calibrate_extrinsics.cpp
            calibrate_mounting.cpp mounting_frames.cpp calibrate_tof.cpp mocap_cli.cpp demo.cpp output_folder.cpp demo_warp.cpp warp_demo_scene.cpp warp_demo_device.cpp devices.cpp
            map_camera.cpp camera_replay.cpp segment_learn.cpp map_depth.cpp depth_replay.cpp replay_frame.cpp overhead.cpp plan.cpp localize_overhead.cpp localize_overhead_stages.cpp eval_overhead.cpp eval_overhead_scoring.cpp run_overhead.cpp overhead_loop.cpp sim_loop.cpp demo_world.cpp demo_pictures.cpp demo_report.cpp demo_scoring.cpp
            cli_checks.cpp cli_demo.cpp cli_plan.cpp cli_calibrate.cpp cli_sim.cpp
            cli_map.cpp cli_overhead.cpp html_page.cpp)
target_link_libraries(stepmap_app PUBLIC stepmap_loop stepmap_mapping stepmap_kernels stepmap_reference stepmap_sim stepmap_planner
                      stepmap_calib stepmap_localize opencv_imgcodecs opencv_imgproc opencv_videoio
                      CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog)
add_executable(stepmap main.cpp)
target_link_libraries(stepmap PRIVATE stepmap_app)
# `stepmap conformance` and `stepmap bench report`.
target_sources(stepmap_app PRIVATE cli_bench.cpp bench_report.cpp bench_report_markdown.cpp bench_report_run.cpp
               cli_conformance.cpp conformance.cpp share_files.cpp)
target_link_libraries(stepmap_app PUBLIC stepmap_conformance)
# The charts of `bench report`, `demo` and `run overhead`: python3 with matplotlib runs a script.
target_sources(stepmap_app PRIVATE python_charts.cpp run_charts.cpp)
# What they read from share/stepmap (apps/share_files.h): the chart scripts and the recorded
# conformance cases, installed beside the program, else the source tree's.
target_compile_definitions(stepmap_app PRIVATE STEPMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(FILES bench_chart.py run_chart.py DESTINATION share/stepmap)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/conformance/cases/ DESTINATION share/stepmap/conformance
        FILES_MATCHING PATTERN "*.case")
