# libFuzzer targets, one per reader or parser (docs/RELIABILITY.md, Fuzzing). Configured only with
# STEPMAP_FUZZ=ON, where the top-level CMakeLists.txt builds base/ and core/ (and nothing else)
# with clang and -fsanitize=fuzzer-no-link,address,undefined. scripts/fuzz.sh builds and runs
# them; the seed corpus of each is corpus/<target>/, and the inputs that once failed are
# regressions/<target>/.

# The stance and chessboard arguments' parsers live in planner/ and calib/. Their two source files
# are self-contained (core/ only), so they are compiled here rather than configuring those whole
# libraries, which would double the fuzz build's time.
add_library(stepmap_fuzz_arguments STATIC ${PROJECT_SOURCE_DIR}/planner/footstep.cpp
                                          ${PROJECT_SOURCE_DIR}/calib/chessboard.cpp)
target_link_libraries(stepmap_fuzz_arguments PUBLIC stepmap_core opencv_core
                      PRIVATE opencv_calib3d opencv_imgproc)

# The conformance case reader (conformance/case_file.cpp) needs core/ only, so it too is compiled
# here rather than configuring the conformance library and the kernels under it.
add_library(stepmap_fuzz_case_file STATIC ${PROJECT_SOURCE_DIR}/conformance/case_file.cpp)
target_link_libraries(stepmap_fuzz_case_file PUBLIC stepmap_core)

# stepmap_fuzz(NAME [LIBRARIES...]): NAME.cpp built as a libFuzzer binary (libFuzzer's main)
# against stepmap_core. scripts/fuzz.sh runs every tests/fuzz/fuzz_*.cpp: a target added here
# needs its corpus/NAME/ and regressions/NAME/ folders and nothing else.
function(stepmap_fuzz name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE stepmap_core ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

stepmap_fuzz(fuzz_c3d)
stepmap_fuzz(fuzz_trc)
stepmap_fuzz(fuzz_recording_csv)
stepmap_fuzz(fuzz_recording_yaml)
stepmap_fuzz(fuzz_recording)
stepmap_fuzz(fuzz_tum)
stepmap_fuzz(fuzz_occupancy_map)
stepmap_fuzz(fuzz_height_map)
stepmap_fuzz(fuzz_calibration)
stepmap_fuzz(fuzz_colour_classes)
stepmap_fuzz(fuzz_robot)
stepmap_fuzz(fuzz_ply)
stepmap_fuzz(fuzz_arguments stepmap_fuzz_arguments)
stepmap_fuzz(fuzz_image opencv_core opencv_imgcodecs)
stepmap_fuzz(fuzz_case_file stepmap_fuzz_case_file)
