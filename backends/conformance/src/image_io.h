// What the image comparisons share (image_compare.cpp): per-channel errors in a tolerance's
// unit, texels quoted in messages, and the images written when a comparison fails.
#pragma once

#include <squall/conformance.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace squall::conformance {

// Formats written as PNG (8-bit unorm and sRGB); everything else is written as EXR.
bool isPngFormat(rhi::Format f);
// A file name part: letters, digits, '-' and '_' kept, everything else '_'.
std::string sanitize(std::string_view s);
// A texel's first n values as a comparison sees them: 8-bit normalised formats as their codes.
std::string fmtTexel(rhi::Format f, const std::array<double, 4>& v, uint32_t n);
// The name of a tolerance's unit for a format ("8-bit levels", "abs", "ulp" ...).
const char* unitName(Unit u, rhi::Format f);
// The error of one channel in a unit (NaN against a number: infinite; NaN against NaN: 0).
double channelError(Unit u, rhi::Format f, uint32_t c, double got, double expected);

// Writes <dir>/<what>.<kind>.<ext> for each (kind, image) in the display values of format, then
// <what>.difference.<ext>: diff scaled so that maxError is white (PNG for 8-bit unorm/sRGB
// formats, EXR otherwise). Appends the paths written to written; returns a message naming them.
std::string writeComparisonImages(const std::filesystem::path& dir, std::string_view what, rhi::Format format,
                                  const std::vector<std::pair<std::string, Image>>& images, const Image& diff,
                                  double maxError, std::vector<std::string>& written);

}  // namespace squall::conformance
