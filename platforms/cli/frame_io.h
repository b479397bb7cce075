// What `squall render`, `squall bench` and `squall report` share: a median, parsing a size,
// making a device and a scene, and writing images without leaving a partial file behind.
#pragma once

#include <squall/rhi/device.h>
#include <squall/techniques/frame.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace squall::cli {

// The median of measurements (0 for none).
double median(std::vector<double> v);

// "1280x720" -> {1280, 720}; throws naming the option.
techniques::RenderSize parseSize(const std::string& text);

// The scene: the built-in town when path is empty, else the file; a time given on the command
// line (anything but -1, which means not given) replaces the scene's; so does a rain intensity.
techniques::Scene makeScene(const std::string& path, double time, double rain = -1);

std::unique_ptr<rhi::Device> makeDevice(const std::string& backend, const std::string& platform, bool validation);

// For a command that runs on every backend (`conformance`, `amber`): the device of backend
// `name`, with --platform applied where that backend has the choice (always when --backend was
// given), and its header line printed. A backend that cannot start here is a note and null,
// unless --backend named it (then the error is thrown).
std::unique_ptr<rhi::Device> openListedBackend(const std::string& name, const std::string& backendOption,
                                               const std::string& platform, bool validation);

// Writes an RGBA8 sRGB image as .png or linear RGBA16F as .exr, through the conformance
// library's writer (the tests' too): to a file beside the target, renamed over it once complete.
void writeImage(const std::filesystem::path& path, const rhi::ImageData& image);
// Throws unless the extension is .png or .exr (checked before rendering; the folder is made
// when the image is written).
void checkImagePath(const std::filesystem::path& path);

}  // namespace squall::cli
