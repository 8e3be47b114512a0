# Host wrappers of the compute shaders, one file per shader (kernels/X.* wraps shaders/X.comp),
# with the device-resident maps they share. Never includes reference/.
add_library(stepmap_kernels
  body_boxes.cpp
  depth_points.cpp
  device_copy.cpp
  device_floor_mosaic.cpp
  device_fma.cpp
  device_gather.cpp
  device_height_map.cpp
  device_layer.cpp
  mask_layer.cpp
  median_heights.cpp
  merge_heights.cpp
  morph_mask.cpp
  occupancy_from_mask.cpp
  scatter_max_heights.cpp
  segment_floor.cpp
  warp_ground.cpp)
# The SPIR-V headers (cmake/Shaders.cmake) are compiled into the library: a build dependency and
# an include path of this target only, never part of what it exports.
foreach(shader IN ITEMS warp_ground depth_points depth_points_native_float scatter_max_heights
                        scatter_max_heights_native_float merge_heights median_heights segment_floor
                        morph_mask occupancy_from_mask device_copy device_fma device_gather)
  add_dependencies(stepmap_kernels shader_${shader}_spv)
endforeach()
target_include_directories(stepmap_kernels PRIVATE ${STEPMAP_SHADER_OUT})
target_link_libraries(stepmap_kernels PUBLIC stepmap_core stepmap_runtime)
