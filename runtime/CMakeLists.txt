# Vulkan only: instance, device choice, memory, pipelines, command recording. Knows nothing of robots.
add_library(stepmap_runtime
  buffer.cpp
  capabilities.cpp
  context.cpp
  frame.cpp
  live_objects.cpp
  pipeline.cpp
  submit_frame.cpp)
target_link_libraries(stepmap_runtime PUBLIC stepmap_base Vulkan::Vulkan)
# Vulkan structs are initialised as `VkFooInfo info{VK_STRUCTURE_TYPE_FOO_INFO};`: the language
# zero-initialises the remaining members, which is exactly what Vulkan wants, so this warning
# would flag the idiom on every struct.
target_compile_options(stepmap_runtime PRIVATE -Wno-missing-field-initializers)
