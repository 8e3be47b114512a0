find_package(GTest REQUIRED)
include(GoogleTest)

add_library(stepmap_test_support STATIC vulkan_fixture.cpp)
target_link_libraries(stepmap_test_support PUBLIC stepmap_runtime GTest::gtest)

function(stepmap_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE stepmap_test_support stepmap_kernels stepmap_reference
                        stepmap_sim GTest::gtest_main opencv_calib3d)
  # One process per test case: a crash or validation error is pinned to its test.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

stepmap_test(test_core test_core.cpp)
stepmap_test(test_capabilities test_capabilities.cpp)
stepmap_test(test_reference_warp test_reference_warp.cpp)
stepmap_test(test_runtime test_runtime.cpp)
target_compile_definitions(test_runtime PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>")
add_dependencies(test_runtime stepmap)
stepmap_test(test_warp_conformance test_warp_conformance.cpp)
stepmap_test(test_planner test_planner.cpp)
target_link_libraries(test_planner PRIVATE stepmap_planner)
# Shared data lives beside the clone (../shared/data); tests that need it skip visibly without it
# and fail in CI.
get_filename_component(STEPMAP_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
target_compile_definitions(test_planner PRIVATE STEPMAP_SHARED_DATA="${STEPMAP_SHARED_DATA}")
stepmap_test(test_mocap test_mocap.cpp)
target_compile_definitions(test_mocap PRIVATE STEPMAP_SHARED_DATA="${STEPMAP_SHARED_DATA}")
stepmap_test(test_localize test_localize.cpp)
target_link_libraries(test_localize PRIVATE stepmap_localize)
stepmap_test(test_calib test_calib.cpp)
target_link_libraries(test_calib PRIVATE stepmap_calib stepmap_localize)
target_compile_definitions(test_calib PRIVATE STEPMAP_SHARED_DATA="${STEPMAP_SHARED_DATA}")
stepmap_test(test_recording test_recording.cpp)
stepmap_test(test_cli_sensor_setup test_cli_sensor_setup.cpp)
target_compile_definitions(test_cli_sensor_setup PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>"
                           STEPMAP_SHARED_DATA="${STEPMAP_SHARED_DATA}")
add_dependencies(test_cli_sensor_setup stepmap)
stepmap_test(test_sim test_sim.cpp)
stepmap_test(test_sim_recording test_sim_recording.cpp)
target_compile_definitions(test_sim_recording PRIVATE STEPMAP_BINARY="$<TARGET_FILE:stepmap>")
target_link_libraries(test_sim_recording PRIVATE stepmap_localize nlohmann_json::nlohmann_json)
add_dependencies(test_sim_recording stepmap)
