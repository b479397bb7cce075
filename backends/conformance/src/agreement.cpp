// Agreement between backends: one case's outputs on two backends compared with each other (see
// compareBackends in conformance.h for the tolerance rule).
#include <squall/conformance.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "image_io.h"
#include <squall/conformance/texels.h>

namespace squall::conformance {

namespace {

using rhi::Format;

std::string fmtNumber(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

std::string describe(const rhi::ImageData& img) {
  return std::to_string(img.width) + "x" + std::to_string(img.height) + " " + rhi::formatInfo(img.format).name;
}

bool sameTolerance(const Output& a, const Output& b) {
  return a.exact == b.exact && (a.exact || (a.tolerance.threshold == b.tolerance.threshold &&
                                            a.tolerance.budget == b.tolerance.budget &&
                                            a.tolerance.unit == b.tolerance.unit && a.channels == b.channels));
}

OutputAgreement compareImages(const Output& ref, const Output& other, const AgreementOptions& opt,
                              std::vector<std::string>& artifacts) {
  OutputAgreement out{.what = ref.what};
  const rhi::ImageData& a = ref.image;
  const rhi::ImageData& b = other.image;
  const Format f = a.format;
  const uint32_t n = rhi::formatInfo(f).channels;
  const Unit unit = ref.exact ? Unit::Native : ref.tolerance.unit;
  out.unit = unitName(unit, f);
  if (b.format != a.format || b.width != a.width || b.height != a.height) {
    out.agrees = false;
    out.maxDifference = INFINITY;
    out.message = opt.referenceBackend + " gave a " + describe(a) + " image, " + opt.otherBackend + " a " + describe(b);
    return out;
  }
  const uint32_t channels = ref.exact || ref.channels == 0 ? n : std::min(ref.channels, n);
  const uint32_t bpt = rhi::formatInfo(f).bytesPerTexel;
  Image diff(a.width, a.height, 1);
  uint32_t maxX = 0, maxY = 0;
  std::string first;
  for (uint32_t y = 0; y < a.height; ++y)
    for (uint32_t x = 0; x < a.width; ++x) {
      const auto va = decodeTexel(f, a.texel(x, y));
      const auto vb = decodeTexel(f, b.texel(x, y));
      double err = 0;
      for (uint32_t c = 0; c < channels; ++c) err = std::max(err, channelError(unit, f, c, vb[c], va[c]));
      bool beyond = false;
      if (ref.exact) {
        beyond = std::memcmp(a.texel(x, y), b.texel(x, y), bpt) != 0;
        // Differing bits with equal values (NaN payloads, -0) disagree too: shown as 1.
        diff.at(x, y, 0) = beyond ? (err > 0 ? err : 1) : 0;
      } else {
        beyond = err > ref.tolerance.threshold;
        diff.at(x, y, 0) = err;
      }
      if (err > out.maxDifference) {
        out.maxDifference = err;
        maxX = x;
        maxY = y;
      }
      if (beyond && ++out.differing <= 8)
        first += "\n  (" + std::to_string(x) + ", " + std::to_string(y) + "): " + opt.referenceBackend + " " +
                 fmtTexel(f, va, channels) + ", " + opt.otherBackend + " " + fmtTexel(f, vb, channels);
    }
  out.total = size_t(a.width) * a.height;
  std::ostringstream msg;
  if (ref.exact) {
    out.agrees = out.differing == 0;
    msg << out.what << " (" << describe(a) << ", identical bits required): " << out.differing << " of " << out.total
        << " texels differ";
  } else {
    out.agrees = out.differing <= ref.tolerance.budget;
    msg << out.what << " (" << describe(a) << ", the case's tolerance " << ref.tolerance.threshold << " " << out.unit
        << ", budget " << ref.tolerance.budget << " pixels): " << out.differing << " of " << out.total
        << " pixels differ by more";
  }
  msg << "; max difference " << out.maxDifference << " " << out.unit;
  if (out.maxDifference > 0) msg << " at (" << maxX << ", " << maxY << ")";
  out.message = msg.str() + first;
  if (!out.agrees && !opt.outputDir.empty()) {
    const auto dir = opt.outputDir / "agreement" / sanitize(opt.otherBackend + "-vs-" + opt.referenceBackend) /
                     sanitize(opt.caseName);
    out.message += "\n" + writeComparisonImages(dir, out.what, f,
                                                {{opt.referenceBackend, decodeImage(a)}, {opt.otherBackend, decodeImage(b)}},
                                                diff, out.maxDifference, artifacts);
  }
  return out;
}

// Buffers (expectBytes is byte-exact): the number of 32-bit words that differ.
OutputAgreement compareBytes(const Output& ref, const Output& other, const AgreementOptions& opt) {
  OutputAgreement out{.what = ref.what, .unit = "words differing"};
  const auto& a = ref.bytes;
  const auto& b = other.bytes;
  if (a.size() != b.size()) {
    out.agrees = false;
    out.maxDifference = INFINITY;
    out.message = out.what + ": " + opt.referenceBackend + " gave " + std::to_string(a.size()) + " bytes, " +
                  opt.otherBackend + " " + std::to_string(b.size());
    return out;
  }
  std::string first;
  for (size_t i = 0; i < a.size(); i += 4) {
    const size_t n = std::min<size_t>(4, a.size() - i);
    uint32_t wa = 0, wb = 0;
    std::memcpy(&wa, a.data() + i, n);
    std::memcpy(&wb, b.data() + i, n);
    if (wa == wb) continue;
    if (++out.differing <= 8) {
      char line[128];
      std::snprintf(line, sizeof line, "\n  byte %zu: %s 0x%08x, %s 0x%08x", i, opt.referenceBackend.c_str(), wa,
                    opt.otherBackend.c_str(), wb);
      first += line;
    }
  }
  out.total = (a.size() + 3) / 4;
  out.maxDifference = double(out.differing);
  out.agrees = out.differing == 0;
  out.message = out.what + " (" + std::to_string(a.size()) + " bytes, identical bytes required): " +
                std::to_string(out.differing) + " of " + std::to_string(out.total) + " 32-bit words differ" + first;
  return out;
}

void addLine(std::string& s, const std::string& line) { s += (s.empty() ? "" : "\n") + line; }

}  // namespace

std::string AgreementResult::summary() const {
  if (maxDifference.empty()) return "-";
  std::string s;
  for (const auto& [unit, value] : maxDifference) s += (s.empty() ? "" : ", ") + fmtNumber(value) + " " + unit;
  return s;
}

AgreementResult compareBackends(const Result& reference, const Result& other, const AgreementOptions& opt) {
  AgreementResult r;
  for (const auto& [res, name] : {std::pair{&reference, &opt.referenceBackend}, std::pair{&other, &opt.otherBackend}})
    if (res->status == Status::Skipped) {
      r.status = Status::Skipped;
      r.message = "skipped on " + *name + ": " + res->message;
      return r;
    }

  std::string notCompared;
  bool anyFailed = false;
  for (const Output& ref : reference.outputs) {
    const auto it = std::find_if(other.outputs.begin(), other.outputs.end(),
                                 [&](const Output& o) { return o.what == ref.what; });
    if (it == other.outputs.end()) {
      notCompared += (notCompared.empty() ? "'" : ", '") + ref.what + "' (" + opt.referenceBackend + " only)";
      continue;
    }
    OutputAgreement a;
    if (ref.isImage() != it->isImage()) {
      a = {.what = ref.what, .agrees = false, .maxDifference = INFINITY, .unit = ref.isImage() ? "image" : "bytes"};
      a.message = ref.what + ": an " + (ref.isImage() ? "image" : "buffer") + " on " + opt.referenceBackend + ", not on " +
                  opt.otherBackend;
    } else {
      a = ref.isImage() ? compareImages(ref, *it, opt, r.artifacts) : compareBytes(ref, *it, opt);
    }
    if (!sameTolerance(ref, *it))
      a.message += "\n  (the case applies another tolerance on " + opt.otherBackend + "; " + opt.referenceBackend +
                   "'s is used)";
    anyFailed = anyFailed || !a.agrees;
    auto unit = std::find_if(r.maxDifference.begin(), r.maxDifference.end(), [&](const auto& u) { return u.first == a.unit; });
    if (unit == r.maxDifference.end())
      r.maxDifference.emplace_back(a.unit, a.maxDifference);
    else
      unit->second = std::max(unit->second, a.maxDifference);
    r.outputs.push_back(std::move(a));
  }
  for (const Output& o : other.outputs)
    if (std::none_of(reference.outputs.begin(), reference.outputs.end(), [&](const Output& ref) { return ref.what == o.what; }))
      notCompared += (notCompared.empty() ? "'" : ", '") + o.what + "' (" + opt.otherBackend + " only)";

  if (r.outputs.empty()) {
    r.status = Status::Skipped;
    r.message = reference.outputs.empty() && other.outputs.empty()
                    ? "the case keeps no image or buffer output to compare"
                    : "no output in common: " + notCompared;
    return r;
  }
  r.status = anyFailed ? Status::Failed : Status::Passed;
  for (const auto& a : r.outputs)
    if (!a.agrees) addLine(r.message, a.message);
  if (!notCompared.empty()) addLine(r.message, "not compared: " + notCompared);
  for (const auto& [res, name] : {std::pair{&reference, &opt.referenceBackend}, std::pair{&other, &opt.otherBackend}})
    if (res->status == Status::Failed) addLine(r.message, "(the case fails its own checks on " + *name + ")");
  return r;
}

}  // namespace squall::conformance
