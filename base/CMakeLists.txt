# The vocabulary every layer shares: Result<T> and Status (header only).
add_library(stepmap_base INTERFACE)
target_link_libraries(stepmap_base INTERFACE stepmap_options)
