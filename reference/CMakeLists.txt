# Scalar oracles of the kernels, one file per shader (reference/X.* has the meaning of
# shaders/X.comp): plain C++, double precision. Never includes kernels/ or runtime/.
add_library(stepmap_reference depth_points.cpp device_copy.cpp device_fma.cpp device_gather.cpp
            median_heights.cpp merge_heights.cpp morph_mask.cpp occupancy_from_mask.cpp
            scatter_max_heights.cpp segment_floor.cpp warp_ground.cpp)
target_link_libraries(stepmap_reference PUBLIC stepmap_core)
target_compile_options(stepmap_reference PRIVATE ${STEPMAP_NO_INTERPOSITION})
