#pragma once
// Scalar oracle of shaders/device_copy.comp: the first src.size() words of `src` into the start of
// `dst` (which holds at least as many); no other word of `dst` changes.
#include <cstdint>
#include <span>

namespace stepmap::reference {

void device_copy(std::span<const std::uint32_t> src, std::span<std::uint32_t> dst);

}  // namespace stepmap::reference
