# One target per shader: shader_<name> puts "shaders/<name>.spv.h" on the include path.
stepmap_add_shader(warp_ground ${CMAKE_CURRENT_SOURCE_DIR}/warp_ground.comp)
stepmap_add_shader(depth_points ${CMAKE_CURRENT_SOURCE_DIR}/depth_points.comp)
stepmap_add_shader(depth_points_native_float ${CMAKE_CURRENT_SOURCE_DIR}/depth_points.comp
                   DEFINES STEPMAP_NATIVE_FLOAT_MAX)
stepmap_add_shader(scatter_max_heights ${CMAKE_CURRENT_SOURCE_DIR}/scatter_max_heights.comp)
stepmap_add_shader(scatter_max_heights_native_float
                   ${CMAKE_CURRENT_SOURCE_DIR}/scatter_max_heights.comp
                   DEFINES STEPMAP_NATIVE_FLOAT_MAX)
stepmap_add_shader(merge_heights ${CMAKE_CURRENT_SOURCE_DIR}/merge_heights.comp)
stepmap_add_shader(median_heights ${CMAKE_CURRENT_SOURCE_DIR}/median_heights.comp)
stepmap_add_shader(segment_floor ${CMAKE_CURRENT_SOURCE_DIR}/segment_floor.comp)
stepmap_add_shader(morph_mask ${CMAKE_CURRENT_SOURCE_DIR}/morph_mask.comp)
stepmap_add_shader(occupancy_from_mask ${CMAKE_CURRENT_SOURCE_DIR}/occupancy_from_mask.comp)
# The device's own limits, which the benchmarks measure the kernels against (bench_device.cpp).
stepmap_add_shader(device_copy ${CMAKE_CURRENT_SOURCE_DIR}/device_copy.comp)
stepmap_add_shader(device_fma ${CMAKE_CURRENT_SOURCE_DIR}/device_fma.comp)
stepmap_add_shader(device_gather ${CMAKE_CURRENT_SOURCE_DIR}/device_gather.comp)
