cmake_minimum_required(VERSION 3.22)
project(stepmap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The libraries are static and position-independent: one self-contained Python module links them
# (python/), and so can a consumer's own shared library (docs/API.md, "Building on stepmap").
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STEPMAP_WERROR "Treat compiler warnings as errors" OFF)
set(STEPMAP_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
option(STEPMAP_BUILD_TESTS "Build the test suite" ON)
option(STEPMAP_BUILD_BENCH "Build the benchmark binary" ON)
option(STEPMAP_BUILD_PYTHON "Build the Python module (python/; skipped without pybind11)" ON)
# The libFuzzer targets of tests/fuzz (docs/RELIABILITY.md): a build of its own (scripts/fuzz.sh,
# build-fuzz/) with clang, of base/, core/ and the targets only, all under
# -fsanitize=fuzzer-no-link,address,undefined.
option(STEPMAP_FUZZ "Build the libFuzzer targets (clang)" OFF)

# What core/ needs; a fuzz build needs no more.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(yaml-cpp REQUIRED)
if(NOT STEPMAP_FUZZ)
  find_package(Vulkan REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(spdlog REQUIRED)
  find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
endif()

# One interface target carries the project's warning, sanitizer and include settings, so every
# library, test and benchmark is built the same way.
add_library(stepmap_options INTERFACE)
# The include scheme: every project header is included as "stepmap/<folder>/<file>.h", in this
# tree as in an installed one (docs/API.md, "Headers"). The build's include root links
# build/include/stepmap/<folder> to each source folder, so nothing is copied and an error points
# at the source.
set(STEPMAP_INCLUDE_ROOT ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${STEPMAP_INCLUDE_ROOT}/stepmap)
foreach(folder IN ITEMS base core runtime shaders kernels reference conformance mapping loop
               planner localize calib sim apps bench tests)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${STEPMAP_INCLUDE_ROOT}/stepmap/${folder}
       SYMBOLIC)
endforeach()
configure_file(cmake/version.h.in ${STEPMAP_INCLUDE_ROOT}/stepmap/version.h @ONLY)
target_include_directories(stepmap_options INTERFACE ${STEPMAP_INCLUDE_ROOT})
target_compile_options(stepmap_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wcast-align -Wunused -Woverloaded-virtual)
# GCC 12's -Wrestrict fires on ordinary std::string concatenation at -O3 (GCC bug 105329, a
# false positive fixed in GCC 13); it is off for that compiler only.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(stepmap_options INTERFACE -Wno-restrict)
endif()
if(STEPMAP_WERROR)
  target_compile_options(stepmap_options INTERFACE -Werror)
endif()
# The libraries are position-independent (the Python module links them into a shared object),
# and with -fPIC the compiler keeps every global function interposable: a call to one from the
# same file is neither inlined nor bound locally. Nothing interposes stepmap's symbols, so the
# CPU libraries whose loops are timed against the kernels and the clock (the scalar references,
# the planner) turn that off (docs/PERFORMANCE.md, "Position-independent code").
# The sanitizer builds, which check correctness rather than speed, leave it on.
set(STEPMAP_NO_INTERPOSITION "")
if(NOT STEPMAP_SANITIZE)
  set(STEPMAP_NO_INTERPOSITION -fno-semantic-interposition)
endif()
if(STEPMAP_SANITIZE)
  target_compile_options(stepmap_options INTERFACE -fsanitize=${STEPMAP_SANITIZE}
                         -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(stepmap_options INTERFACE -fsanitize=${STEPMAP_SANITIZE})
endif()

# STEPMAP_FUZZ: every library a fuzz target links is instrumented for libFuzzer's coverage and
# built with ASan and UBSan, as STEPMAP_SANITIZE would; the targets themselves add
# -fsanitize=fuzzer (tests/fuzz/CMakeLists.txt). Only base/, core/ and tests/fuzz/ are configured:
# the readers are all in core/, and no Vulkan, Embree or app is needed to fuzz them.
if(STEPMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "STEPMAP_FUZZ=ON needs clang (CXX=clang++): libFuzzer is clang's. "
                        "scripts/fuzz.sh configures build-fuzz/ so.")
  endif()
  if(STEPMAP_SANITIZE)
    message(FATAL_ERROR "STEPMAP_FUZZ=ON sets its own sanitizers: leave STEPMAP_SANITIZE empty")
  endif()
  target_compile_options(stepmap_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(stepmap_options INTERFACE -fsanitize=address,undefined)
  add_subdirectory(base)
  add_subdirectory(core)
  add_subdirectory(tests/fuzz)
  return()
endif()

include(cmake/Shaders.cmake)

add_subdirectory(base)
add_subdirectory(core)
add_subdirectory(runtime)
add_subdirectory(shaders)
add_subdirectory(kernels)
add_subdirectory(reference)
add_subdirectory(conformance)
add_subdirectory(sim)
add_subdirectory(planner)
add_subdirectory(localize)
add_subdirectory(calib)
add_subdirectory(mapping)
add_subdirectory(loop)
add_subdirectory(apps)

if(STEPMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STEPMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(STEPMAP_BUILD_PYTHON)
  add_subdirectory(python)
endif()

include(cmake/Install.cmake)
