#pragma once
#include <vulkan/vulkan.h>

#include <string>

#include "stepmap/base/result.h"

namespace stepmap::vk {

const char* result_name(VkResult result);

inline Error vk_error(const char* what, VkResult result) {
  return make_error(std::string(what) + " failed: " + result_name(result));
}

}  // namespace stepmap::vk

// Returns an Error naming the call and the VkResult when a Vulkan call does not succeed.
#define STEPMAP_VK_TRY(call)                                     \
  do {                                                           \
    const VkResult stepmap_vk_result_ = (call);                  \
    if (stepmap_vk_result_ != VK_SUCCESS) {                      \
      return ::stepmap::vk::vk_error(#call, stepmap_vk_result_); \
    }                                                            \
  } while (false)
