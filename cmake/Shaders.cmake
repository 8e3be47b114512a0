# Compiles one GLSL compute shader to SPIR-V at build time and wraps the words in a C++ header in
# the build tree (never the source tree). Each shader becomes an INTERFACE target `shader_<name>`
# that a kernel links to get the header on its include path:
#   #include "stepmap/shaders/<name>.spv.h"   // defines: inline constexpr uint32_t <name>_spv[] = {...}
set(STEPMAP_SHADER_OUT ${PROJECT_BINARY_DIR}/generated)

#
# Optional DEFINES compile one source into variants (a shader that needs a device feature gets its
# own module, so a device without the feature never sees the capability):
#   stepmap_add_shader(<name> <source> DEFINES NAME[=VALUE] ...)
function(stepmap_add_shader name source)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "DEFINES")
  set(define_flags "")
  foreach(d IN LISTS arg_DEFINES)
    list(APPEND define_flags "-D${d}")
  endforeach()
  set(spv_header ${STEPMAP_SHADER_OUT}/stepmap/shaders/${name}.spv.h)
  set(depfile ${STEPMAP_SHADER_OUT}/stepmap/shaders/${name}.d)
  add_custom_command(
    OUTPUT ${spv_header}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${STEPMAP_SHADER_OUT}/stepmap/shaders
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 -I${PROJECT_SOURCE_DIR}/shaders
            ${define_flags} --vn ${name}_spv --depfile ${depfile} -o ${spv_header} ${source}
    MAIN_DEPENDENCY ${source}
    DEPFILE ${depfile}
    COMMENT "glslang: ${name}.comp -> SPIR-V header"
    VERBATIM)
  add_custom_target(shader_${name}_spv DEPENDS ${spv_header})
  add_library(shader_${name} INTERFACE)
  target_include_directories(shader_${name} INTERFACE ${STEPMAP_SHADER_OUT})
  add_dependencies(shader_${name} shader_${name}_spv)
endfunction()
