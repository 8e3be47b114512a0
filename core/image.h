#pragma once
// Plain images: contiguous bytes, row 0 at the top, RGB order in memory (OpenCV's BGR is converted
// at the file boundary in image_io).
#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace stepmap {

struct ImageRGB8 {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 3 bytes, R G B

  ImageRGB8() = default;
  ImageRGB8(std::uint32_t w, std::uint32_t h)
      : width(w), height(h), pixels(std::size_t{w} * h * 3) {}

  std::size_t size_bytes() const { return pixels.size(); }
  std::uint8_t* at(std::uint32_t x, std::uint32_t y) {
    return &pixels[(std::size_t{y} * width + x) * 3];
  }
  const std::uint8_t* at(std::uint32_t x, std::uint32_t y) const {
    return &pixels[(std::size_t{y} * width + x) * 3];
  }
};

// A borrowed view of raw RGB8 bytes, as a camera driver hands them over.
struct ImageRGB8View {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::span<const std::uint8_t> pixels;

  ImageRGB8View() = default;
  ImageRGB8View(std::uint32_t w, std::uint32_t h, std::span<const std::uint8_t> p)
      : width(w), height(h), pixels(p) {}
  ImageRGB8View(const ImageRGB8& image)  // NOLINT(google-explicit-constructor)
      : width(image.width), height(image.height), pixels(image.pixels) {}
};

// RGB8 pixels to four bytes each, R, G, B and 0 (a 32-bit word with R in the low byte, as a
// device reads it): `rgbx` holds rgb.size() / 3 pixels. On little-endian hosts four pixels at a
// time, from three words.
inline void expand_rgb8_to_rgbx8(std::span<const std::uint8_t> rgb, std::span<std::byte> rgbx) {
  const std::size_t n = std::min(rgb.size() / 3, rgbx.size() / 4);
  const std::uint8_t* src = rgb.data();
  std::byte* dst = rgbx.data();
  std::size_t i = 0;
  if constexpr (std::endian::native == std::endian::little) {
    for (; i + 4 <= n; i += 4) {
      std::uint32_t in[3];
      std::memcpy(in, src + 3 * i, sizeof in);
      const std::uint32_t out[4] = {in[0] & 0xFFFFFFu, (in[0] >> 24) | ((in[1] & 0xFFFFu) << 8),
                                    (in[1] >> 16) | ((in[2] & 0xFFu) << 16), in[2] >> 8};
      std::memcpy(dst + 4 * i, out, sizeof out);
    }
  }
  const std::uint8_t* in = src + 3 * i;
  for (std::byte* out = dst + 4 * i; out != dst + 4 * n; out += 4, in += 3) {
    out[0] = std::byte{in[0]};
    out[1] = std::byte{in[1]};
    out[2] = std::byte{in[2]};
    out[3] = std::byte{0};
  }
}

// Packs and unpacks the mosaic's per-cell colour: R in the low byte, then G, B, A (A = 255 seen).
constexpr std::uint32_t pack_rgba(std::uint32_t r, std::uint32_t g, std::uint32_t b,
                                  std::uint32_t a = 255) {
  return r | (g << 8) | (b << 16) | (a << 24);
}
constexpr std::uint8_t channel_of(std::uint32_t rgba, int c) {
  return static_cast<std::uint8_t>((rgba >> (8 * c)) & 0xFFu);
}

}  // namespace stepmap
