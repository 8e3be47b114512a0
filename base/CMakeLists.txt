# The vocabulary every layer shares: Result<T> and Status (header only).
add_library(stepmap_base INTERFACE)
# The project's build settings (warnings, sanitizers, the include root) stay in the build: an
# installed stepmap_base carries only the language level and P/include (cmake/Install.cmake).
target_link_libraries(stepmap_base INTERFACE $<BUILD_INTERFACE:stepmap_options>)
target_compile_features(stepmap_base INTERFACE cxx_std_20)
