# Host wrappers of the compute shaders, one file per shader (kernels/X.* wraps shaders/X.comp),
# with the device-resident maps they share. Never includes reference/.
add_library(stepmap_kernels
  body_boxes.cpp
  depth_points.cpp
  device_floor_mosaic.cpp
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
target_link_libraries(stepmap_kernels PUBLIC stepmap_core stepmap_runtime PRIVATE shader_warp_ground shader_depth_points
                      shader_depth_points_native_float
                      shader_scatter_max_heights shader_scatter_max_heights_native_float
                      shader_merge_heights shader_median_heights
                      shader_segment_floor shader_morph_mask shader_occupancy_from_mask)
