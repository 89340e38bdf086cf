/// The per-pixel outputs of `grugsim run --set run.exr=true --set run.heatmaps=true` (fixture
/// grugsim_run.pixel_buffers, Stanford Bunny, GrUG 128, 32x32): read back with OpenImageIO,
/// they hold the frame's own figures: as many finite depths and triangle ids as rays hit, and
/// per-pixel work that sums to the run's statistics. No fmt here (see models/cli/png_writer.h).

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace {

const std::string DIR = std::string(GRUG_BINARY_DIR) + "/tests/cli/pixel_buffers/";
constexpr int SIZE = 32;

template <typename T>
std::vector<T> read_image(const std::string& file, OIIO::TypeDesc type,
                          std::vector<std::string>* channels = nullptr) {
  auto in = OIIO::ImageInput::open(DIR + file);
  EXPECT_TRUE(in) << file << ": " << OIIO::geterror();
  if (!in)
    return {};
  const OIIO::ImageSpec& spec = in->spec();
  EXPECT_EQ(spec.width, SIZE);
  EXPECT_EQ(spec.height, SIZE);
  if (channels)
    *channels = spec.channelnames;
  std::vector<T> data(size_t{SIZE} * SIZE * spec.nchannels);
  EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, type, data.data())) << in->geterror();
  return data;
}

double stat(const nlohmann::json& stats, const std::string& key) {
  return stats.at(key).at("value").get<double>();
}

} // namespace

TEST(PixelBuffers, HoldTheFramesFigures) {
  std::ifstream f(DIR + "stats.json");
  ASSERT_TRUE(f) << "run the fixture grugsim_run.pixel_buffers first";
  const nlohmann::json stats = nlohmann::json::parse(f);
  const double hits = stat(stats, "rays.hit");
  ASSERT_GT(hits, 0);

  std::vector<std::string> ch;
  const std::vector<float> depth = read_image<float>("depth.exr", OIIO::TypeDesc::FLOAT, &ch);
  ASSERT_EQ(ch, std::vector<std::string>{"Z"});
  const std::vector<uint32_t> ids =
      read_image<uint32_t>("triangle_id.exr", OIIO::TypeDesc::UINT32, &ch);
  ASSERT_EQ(ch, std::vector<std::string>{"id"});
  ASSERT_EQ(depth.size(), ids.size());
  size_t finite = 0;
  for (size_t i = 0; i < depth.size(); ++i) {
    const bool hit = std::isfinite(depth[i]);
    finite += hit;
    EXPECT_EQ(hit, ids[i] != 0xFFFFFFFFu) << "pixel " << i;
    if (hit)
      EXPECT_GT(depth[i], 0.0f) << "pixel " << i;
    else
      EXPECT_TRUE(std::isinf(depth[i]) && depth[i] > 0) << "pixel " << i;
  }
  EXPECT_EQ(static_cast<double>(finite), hits);

  // OpenEXR keeps channels sorted by name: find each by its name.
  const std::vector<float> work = read_image<float>("work.exr", OIIO::TypeDesc::FLOAT, &ch);
  ASSERT_EQ(ch.size(), 4u);
  const std::pair<const char*, const char*> counts[] = {{"down_steps", "traversal.down_steps"},
                                                        {"leaves", "traversal.leaves"},
                                                        {"tests", "traversal.intersection_tests"},
                                                        {"groups", "traversal.grug_iterations"}};
  for (const auto& [channel, key] : counts) {
    const auto it = std::find(ch.begin(), ch.end(), channel);
    ASSERT_NE(it, ch.end()) << "work.exr has no channel " << channel;
    const size_t c = static_cast<size_t>(it - ch.begin());
    double sum = 0;
    for (size_t i = c; i < work.size(); i += 4)
      sum += work[i];
    EXPECT_EQ(sum, stat(stats, key)) << channel;
  }

  for (const char* png : {"heat_down_steps.png", "heat_tests.png", "heat_groups.png"}) {
    const std::vector<uint8_t> rgb = read_image<uint8_t>(png, OIIO::TypeDesc::UINT8);
    bool varies = false;
    for (size_t i = 3; i < rgb.size(); ++i)
      varies |= rgb[i] != rgb[i % 3];
    EXPECT_TRUE(varies) << png << " is one colour";
  }
}
