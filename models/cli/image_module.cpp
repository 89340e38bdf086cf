/// The image writers' module (libgrug_image_io.so): the one file of grugsim that includes
/// OpenImageIO, loaded by png_writer.cpp with dlopen. OpenImageIO pulls in some 260 shared
/// libraries whose loading takes about 0.45 s; as a module they load on a thread of their own
/// while the scene compiles and the frame runs, instead of before main(). The entry points are
/// C functions (a stable ABI for dlsym) that report an error into the caller's buffer.

#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace {

int fail(char* error, size_t size, const std::string& text) {
  std::snprintf(error, size, "%s", text.c_str());
  return 0;
}

int write_image(const char* path, const OIIO::ImageSpec& spec, const OIIO::TypeDesc& type,
                const void* data, const char* kind, char* error, size_t size) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out)
    return fail(error, size, std::string(path) + ": cannot create " + kind + " writer");
  if (!out->open(path, spec) || !out->write_image(type, data) || !out->close())
    return fail(error, size, std::string(path) + ": " + out->geterror());
  return 1;
}

} // namespace

extern "C" {

/// `rgba` (0xAABBGGRR per pixel, rows from the top) as an 8-bit RGB PNG; 1, or 0 with `error`.
__attribute__((visibility("default"))) int grug_image_write_png(const char* path, uint32_t width,
                                                                uint32_t height,
                                                                const uint32_t* rgba, char* error,
                                                                size_t error_size) {
  std::vector<uint8_t> rgb(size_t{width} * height * 3);
  for (size_t i = 0; i < rgb.size() / 3; ++i)
    for (int c = 0; c < 3; ++c)
      rgb[3 * i + c] = static_cast<uint8_t>(rgba[i] >> (8 * c));
  const OIIO::ImageSpec spec(static_cast<int>(width), static_cast<int>(height), 3,
                             OIIO::TypeDesc::UINT8);
  return write_image(path, spec, OIIO::TypeDesc::UINT8, rgb.data(), "a PNG", error, error_size);
}

/// `channels` channels of 32-bit floats (or, `uint_data`, one UINT channel) per pixel as a
/// ZIP-compressed OpenEXR file; 1, or 0 with `error`.
__attribute__((visibility("default"))) int
grug_image_write_exr(const char* path, uint32_t width, uint32_t height, uint32_t channels,
                     const char* const* names, const float* data, const uint32_t* uint_data,
                     char* error, size_t error_size) {
  const OIIO::TypeDesc type = uint_data ? OIIO::TypeDesc::UINT32 : OIIO::TypeDesc::FLOAT;
  OIIO::ImageSpec spec(static_cast<int>(width), static_cast<int>(height),
                       static_cast<int>(channels), type);
  spec.channelnames.assign(names, names + channels);
  spec.attribute("compression", "zip");
  return write_image(path, spec, type, uint_data ? static_cast<const void*>(uint_data) : data,
                     "an OpenEXR", error, error_size);
}

} // extern "C"
