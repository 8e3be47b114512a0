# One target per shader: shader_<name> puts "shaders/<name>.spv.h" on the include path.
stepmap_add_shader(warp_ground ${CMAKE_CURRENT_SOURCE_DIR}/warp_ground.comp)
