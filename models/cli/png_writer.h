#pragma once
/// Image files (PNG, OpenEXR), written by the module libgrug_image_io.so (image_module.cpp, the
/// only code that includes OpenImageIO), which is loaded on a thread of its own: OpenImageIO's
/// 260 shared libraries take about 0.45 s to load, which then overlaps the scene compiler and
/// the frame. (OpenImageIO's headers also carry a header-only copy of fmt in fmt's namespace: in
/// a module of its own, none of its inline functions can stand in for libfmt's, an ODR clash
/// AddressSanitizer once caught as a stack overflow in fmt::vprint.)

#include <cstdint>
#include <string>
#include <vector>

namespace cli {

/// Starts loading the module on a thread of its own (once; the writers below wait for it).
void start_loading_image_writers();
/// Waits until a load that was started has ended (main() before it returns: exiting while the
/// loader thread runs OpenImageIO's static constructors aborts in them).
void wait_for_image_writers();

/// Writes `rgba` (0xAABBGGRR per pixel, rows from the top) as an 8-bit RGB PNG; throws
/// std::runtime_error naming the file on failure (or the module when it cannot be loaded).
void write_png(const std::string& path, uint32_t width, uint32_t height,
               const std::vector<uint32_t>& rgba);

/// Writes `data` (channels.size() floats per pixel, interleaved, rows from the top) as a
/// 32-bit float OpenEXR file whose channels have those names (ZIP compression); throws
/// std::runtime_error naming the file on failure.
void write_exr(const std::string& path, uint32_t width, uint32_t height,
               const std::vector<std::string>& channels, const std::vector<float>& data);

/// Writes `data` (one 32-bit unsigned value per pixel, rows from the top) as an OpenEXR file
/// with the single UINT channel `channel`.
void write_exr_uint(const std::string& path, uint32_t width, uint32_t height,
                    const std::string& channel, const std::vector<uint32_t>& data);

} // namespace cli
