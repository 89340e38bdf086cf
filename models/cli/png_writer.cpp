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

} // namespace cli
