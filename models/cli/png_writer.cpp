#include "models/cli/png_writer.h"

#include <OpenImageIO/imageio.h>

#include <stdexcept>

namespace cli {

void write_png(const std::string& path, uint32_t width, uint32_t height,
               const std::vector<uint32_t>& rgba) {
  std::vector<uint8_t> rgb(size_t{width} * height * 3);
  for (size_t i = 0; i < rgb.size() / 3; ++i)
    for (int c = 0; c < 3; ++c)
      rgb[3 * i + c] = static_cast<uint8_t>(rgba[i] >> (8 * c));
  auto out = OIIO::ImageOutput::create(path);
  if (!out)
    throw std::runtime_error(path + ": cannot create a PNG writer");
  const OIIO::ImageSpec spec(static_cast<int>(width), static_cast<int>(height), 3,
                             OIIO::TypeDesc::UINT8);
  if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb.data()) ||
      !out->close())
    throw std::runtime_error(path + ": " + out->geterror());
}

namespace {

void write_exr_image(const std::string& path, OIIO::ImageSpec spec, const OIIO::TypeDesc& type,
                     const void* data) {
  spec.attribute("compression", "zip");
  auto out = OIIO::ImageOutput::create(path);
  if (!out)
    throw std::runtime_error(path + ": cannot create an OpenEXR writer");
  if (!out->open(path, spec) || !out->write_image(type, data) || !out->close())
    throw std::runtime_error(path + ": " + out->geterror());
}

} // namespace

void write_exr(const std::string& path, uint32_t width, uint32_t height,
               const std::vector<std::string>& channels, const std::vector<float>& data) {
  if (channels.empty() || data.size() != size_t{width} * height * channels.size())
    throw std::runtime_error(path + ": the data does not fill the image's channels");
  OIIO::ImageSpec spec(static_cast<int>(width), static_cast<int>(height),
                       static_cast<int>(channels.size()), OIIO::TypeDesc::FLOAT);
  spec.channelnames = channels;
  write_exr_image(path, spec, OIIO::TypeDesc::FLOAT, data.data());
}

void write_exr_uint(const std::string& path, uint32_t width, uint32_t height,
                    const std::string& channel, const std::vector<uint32_t>& data) {
  if (data.size() != size_t{width} * height)
    throw std::runtime_error(path + ": the data does not fill the image");
  OIIO::ImageSpec spec(static_cast<int>(width), static_cast<int>(height), 1,
                       OIIO::TypeDesc::UINT32);
  spec.channelnames = {channel};
  write_exr_image(path, spec, OIIO::TypeDesc::UINT32, data.data());
}

} // namespace cli
