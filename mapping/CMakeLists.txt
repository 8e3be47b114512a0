# The public online API: the sensor paths, assembled once, and the map builder over them, with a
# vulkan backend (kernels/) and a reference backend (reference/).
add_library(stepmap_mapping camera_path.cpp depth_path.cpp map_builder.cpp
            reference_map_builder.cpp vulkan_map_builder.cpp online_mapper.cpp)
target_link_libraries(stepmap_mapping PUBLIC stepmap_kernels stepmap_reference stepmap_core
                      stepmap_runtime stepmap_localize)
