# Scalar oracles of the kernels: plain C++, double precision. Never includes kernels/ or runtime/.
add_library(stepmap_reference warp_ground.cpp depth_points.cpp height_map_ops.cpp camera_path.cpp)
target_link_libraries(stepmap_reference PUBLIC stepmap_core)
