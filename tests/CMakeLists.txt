find_package(GTest REQUIRED)
include(GoogleTest)

add_library(stepmap_test_support STATIC vulkan_fixture.cpp)
target_link_libraries(stepmap_test_support PUBLIC stepmap_runtime GTest::gtest)

# Scratch files go under this build tree's own tmp/ (TMPDIR, which fs::temp_directory_path reads):
# the tests name their files, so two suites running at once on one machine (a plain and a
# sanitizer build, or two clones) would otherwise write over each other's.
set(STEPMAP_TEST_TMPDIR "${CMAKE_BINARY_DIR}/tmp")
file(MAKE_DIRECTORY "${STEPMAP_TEST_TMPDIR}")

# A sanitizer build runs about six times slower, and its simulator threads share the cores with
# the other ctest job's, so its time limit is three times the plain build's.
set(STEPMAP_TEST_TIMEOUT 600)
if(STEPMAP_SANITIZE)
  set(STEPMAP_TEST_TIMEOUT 1800)
endif()

# stepmap_test(NAME SOURCES... [LONG gtest-pattern]): the cases LONG matches (a gtest filter,
# patterns separated by ':') get the ctest label `long`. They are the walks over whole simulated
# recordings that take a minute or more each under ASan on two cores (15-50 s in a plain build,
# 60-350 s under ASan on 2026-12-24; 700 s in all at -j2, and one passed 600 s on a slower CI
# machine). The sanitizer pass leaves them out (ctest -LE long, scripts/test.sh); the short cases
# run the same code under the sanitizers on a few frames.
function(stepmap_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "LONG" "")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE stepmap_test_support stepmap_kernels stepmap_reference
                        stepmap_conformance stepmap_sim GTest::gtest_main opencv_calib3d)
  # One process per test case: a crash or validation error is pinned to its test.
  set(properties TIMEOUT ${STEPMAP_TEST_TIMEOUT} ENVIRONMENT "TMPDIR=${STEPMAP_TEST_TMPDIR}")
  if(arg_LONG)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${arg_LONG}"
                         PROPERTIES ${properties})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${arg_LONG}"
                         PROPERTIES ${properties} LABELS long)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
  endif()
endfunction()

stepmap_test(test_core test_core.cpp)
stepmap_test(test_capabilities test_capabilities.cpp)
stepmap_test(test_reference_warp test_reference_warp.cpp)
stepmap_test(test_runtime test_runtime.cpp)
target_compile_definitions(test_runtime PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>")
add_dependencies(test_runtime stepmap)
stepmap_test(test_warp_conformance test_warp_conformance.cpp)
stepmap_test(test_planner test_planner_lattice.cpp test_planner_heuristic.cpp test_planner_search.cpp
             test_planner_replan.cpp)
target_link_libraries(test_planner PRIVATE stepmap_planner)
# The real files of tests/data (tests/test_data.h).
set(STEPMAP_TEST_DATA "${PROJECT_SOURCE_DIR}/tests/data")
target_compile_definitions(test_planner PRIVATE STEPMAP_TEST_DATA="${STEPMAP_TEST_DATA}")
stepmap_test(test_mocap test_mocap.cpp)
target_compile_definitions(test_mocap PRIVATE STEPMAP_TEST_DATA="${STEPMAP_TEST_DATA}")
stepmap_test(test_localize test_localize.cpp)
target_link_libraries(test_localize PRIVATE stepmap_localize)
stepmap_test(test_clock_offset test_clock_offset.cpp)
target_link_libraries(test_clock_offset PRIVATE stepmap_localize)
stepmap_test(test_mounting test_mounting.cpp)
target_link_libraries(test_mounting PRIVATE stepmap_localize)
stepmap_test(test_calib test_calib.cpp)
target_link_libraries(test_calib PRIVATE stepmap_calib stepmap_localize)
target_compile_definitions(test_calib PRIVATE STEPMAP_TEST_DATA="${STEPMAP_TEST_DATA}")
stepmap_test(test_recording test_recording.cpp)
stepmap_test(test_hostile_input test_hostile_input.cpp)
stepmap_test(test_cli_sensor_setup test_cli_sensor_setup.cpp)
target_compile_definitions(test_cli_sensor_setup PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>"
                           STEPMAP_TEST_DATA="${STEPMAP_TEST_DATA}")
add_dependencies(test_cli_sensor_setup stepmap)
stepmap_test(test_cli_plan test_cli_plan.cpp)
target_compile_definitions(test_cli_plan PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>")
target_link_libraries(test_cli_plan PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_cli_plan stepmap)
stepmap_test(test_cli_bad_input test_cli_bad_input.cpp)
target_compile_definitions(test_cli_bad_input PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>"
                           STEPMAP_TEST_DATA="${STEPMAP_TEST_DATA}")
add_dependencies(test_cli_bad_input stepmap)
stepmap_test(test_cli_conventions test_cli_conventions.cpp)
target_compile_definitions(test_cli_conventions PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>")
add_dependencies(test_cli_conventions stepmap)
stepmap_test(test_sim test_sim.cpp)
stepmap_test(test_sim_recording test_sim_recording.cpp)
target_compile_definitions(test_sim_recording PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>")
target_link_libraries(test_sim_recording PRIVATE stepmap_localize nlohmann_json::nlohmann_json)
add_dependencies(test_sim_recording stepmap)
stepmap_test(test_kinematics test_kinematics.cpp)
stepmap_test(test_depth_conformance test_depth_conformance.cpp)
stepmap_test(test_camera_conformance test_camera_conformance.cpp)
# The suite of `stepmap conformance` as tests, and the command on a deliberately broken kernel:
# test-only SPIR-V made from shaders/merge_heights.comp with one instruction changed.
set(STEPMAP_BROKEN_SPIRV ${CMAKE_CURRENT_BINARY_DIR}/broken_merge_heights.spv)
add_custom_command(
  OUTPUT ${STEPMAP_BROKEN_SPIRV}
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shaders/make_broken_spirv.sh ${GLSLANG_VALIDATOR}
          ${PROJECT_SOURCE_DIR}/shaders ${STEPMAP_BROKEN_SPIRV}
  DEPENDS ${PROJECT_SOURCE_DIR}/shaders/merge_heights.comp
          ${CMAKE_CURRENT_SOURCE_DIR}/shaders/make_broken_spirv.sh
  COMMENT "test-only SPIR-V: a broken merge_heights"
  VERBATIM)
add_custom_target(broken_merge_heights_spv DEPENDS ${STEPMAP_BROKEN_SPIRV})
stepmap_test(test_conformance_suite test_conformance_suite.cpp)
target_compile_definitions(test_conformance_suite PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>"
                           STEPMAP_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders"
                           STEPMAP_BROKEN_SPIRV="${STEPMAP_BROKEN_SPIRV}")
target_link_libraries(test_conformance_suite PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_conformance_suite stepmap broken_merge_heights_spv)
# The recorded cases of conformance/cases/, made from a simulator recording; the test remakes
# them and compares.
add_executable(stepmap_make_recorded_cases make_recorded_cases.cpp)
target_link_libraries(stepmap_make_recorded_cases PRIVATE stepmap_conformance stepmap_localize)
add_test(NAME recorded_cases
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/recorded_cases_test.sh $<TARGET_FILE:stepmap>
                 $<TARGET_FILE:stepmap_make_recorded_cases> ${PROJECT_SOURCE_DIR}/conformance/cases)
set_tests_properties(recorded_cases PROPERTIES ENVIRONMENT "TMPDIR=${STEPMAP_TEST_TMPDIR}")
stepmap_test(test_map_depth test_map_depth.cpp LONG "MapDepth.Simulated*")
target_compile_definitions(test_map_depth PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>")
target_link_libraries(test_map_depth PRIVATE nlohmann_json::nlohmann_json stepmap_planner)
add_dependencies(test_map_depth stepmap)
stepmap_test(test_terrain_features test_terrain_features.cpp)
target_link_libraries(test_terrain_features PRIVATE stepmap_planner)
stepmap_test(test_map_camera test_map_camera.cpp
             LONG "MapCamera.Simulated*:MapCamera.Moved*:MapCamera.ClockOffset*:MapCamera.MountingRefined*")
target_compile_definitions(test_map_camera PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>")
target_link_libraries(test_map_camera PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_map_camera stepmap)
stepmap_test(test_overhead test_overhead.cpp LONG "RunOverhead.*")
target_compile_definitions(test_overhead PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>")
target_link_libraries(test_overhead PRIVATE stepmap_localize nlohmann_json::nlohmann_json)
add_dependencies(test_overhead stepmap)
stepmap_test(test_loop test_loop.cpp LONG "DemoBackends.*:Seeds/DemoTofLoop.*")
target_compile_definitions(test_loop PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>")
target_link_libraries(test_loop PRIVATE nlohmann_json::nlohmann_json opencv_imgcodecs opencv_videoio)
add_dependencies(test_loop stepmap)
stepmap_test(test_mapping test_mapping.cpp)
target_link_libraries(test_mapping PRIVATE stepmap_mapping stepmap_planner)
stepmap_test(test_online_mapper test_online_mapper.cpp)
target_link_libraries(test_online_mapper PRIVATE stepmap_mapping)

# The layering of scripts/layers.txt holds on the tree, and its check catches planted violations.
find_program(STEPMAP_PYTHON3 python3 REQUIRED)
add_test(NAME layering COMMAND bash ${PROJECT_SOURCE_DIR}/tests/layering_test.sh)
# The demo's report.html in Debian's chromium, headless (skips with 77 without it).
add_test(NAME report_browser COMMAND bash ${PROJECT_SOURCE_DIR}/tests/report_browser_test.sh
         $<TARGET_FILE:stepmap>)
set_tests_properties(report_browser PROPERTIES SKIP_RETURN_CODE 77 LABELS browser)
# docs/API.md shows the example that scripts/check_install.sh builds against an installed prefix.
add_test(NAME api_doc_example COMMAND ${STEPMAP_PYTHON3}
         ${PROJECT_SOURCE_DIR}/scripts/check_api_example.py ${PROJECT_SOURCE_DIR})
stepmap_test(test_closed_loop test_closed_loop.cpp)
target_link_libraries(test_closed_loop PRIVATE stepmap_loop)
stepmap_test(test_weighted_astar test_weighted_astar.cpp)
target_link_libraries(test_weighted_astar PRIVATE stepmap_planner)
# The demo's own wiring (apps/), run in-process.
stepmap_test(test_demo_view test_demo_view.cpp)
target_link_libraries(test_demo_view PRIVATE stepmap_app)
stepmap_test(test_output_folder test_output_folder.cpp)
target_link_libraries(test_output_folder PRIVATE stepmap_app)
# `stepmap bench report`: its pure functions in-process, the command on the binary.
stepmap_test(test_bench_report test_bench_report.cpp)
target_compile_definitions(test_bench_report PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>")
target_link_libraries(test_bench_report PRIVATE stepmap_app nlohmann_json::nlohmann_json
                      opencv_imgcodecs)
add_dependencies(test_bench_report stepmap)
# The charts along a closed-loop run (apps/run_charts.h): their series in-process, their drawing.
stepmap_test(test_run_charts test_run_charts.cpp)
target_link_libraries(test_run_charts PRIVATE stepmap_app nlohmann_json::nlohmann_json
                      opencv_imgcodecs)
