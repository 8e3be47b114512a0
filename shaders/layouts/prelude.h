#ifndef STEPMAP_LAYOUTS_PRELUDE_H
#define STEPMAP_LAYOUTS_PRELUDE_H
// Shared by GLSL and C++: the push-constant structs in this folder are written once in the common
// subset of both languages and included by the shader (GL_GOOGLE_include_directive) and by its
// host wrapper. Members are vec4/uvec4 only, so std430 (push constants) and C++ agree on every
// offset; each header static_asserts them on the C++ side.
#ifdef __cplusplus
#include <cstddef>
#include <cstdint>
namespace stepmap::layouts {
struct alignas(16) vec4 {
  float x, y, z, w;
};
struct alignas(16) uvec4 {
  std::uint32_t x, y, z, w;
};
}  // namespace stepmap::layouts
#define STEPMAP_LAYOUT_NAMESPACE_BEGIN namespace stepmap::layouts {
#define STEPMAP_LAYOUT_NAMESPACE_END }
#else
#define STEPMAP_LAYOUT_NAMESPACE_BEGIN
#define STEPMAP_LAYOUT_NAMESPACE_END
#endif
#endif
