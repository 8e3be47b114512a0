# The conformance suite (conformance/suite.h): every kernel against its scalar oracle on cases
# drawn from a seed, kept and replayed as files. `stepmap conformance` and the ctest conformance
# tests both run it.
add_library(stepmap_conformance case_file.cpp case_codec.cpp suite.cpp warp_ground.cpp
            depth_points.cpp device_limits.cpp merge_heights.cpp segment_floor.cpp)
target_link_libraries(stepmap_conformance PUBLIC stepmap_kernels stepmap_reference stepmap_core
                      stepmap_runtime)
