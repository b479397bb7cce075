#include <squall/conformance.h>
#include <squall/shaders.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include <squall/conformance/texels.h>

SQUALL_DECLARE_SHADER_LIBRARY(squall_conformance_shaders)

namespace squall::conformance {

namespace {

// Thrown by Context::skip; caught by runCase only.
struct SkipCase {
  std::string reason;
};

std::string fmtDouble(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

}  // namespace

const char* toString(Status s) {
  switch (s) {
    case Status::Passed: return "passed";
    case Status::Failed: return "failed";
    case Status::Skipped: return "skipped";
  }
  return "?";
}

std::filesystem::path defaultOutputDir() {
  if (const char* env = std::getenv("SQUALL_TEST_OUTPUT"); env && *env) return env;
  return std::filesystem::current_path() / "conformance-output";
}

Image::Image(uint32_t w, uint32_t h, uint32_t c, std::array<double, 4> fill)
    : width(w), height(h), channels(c), values(size_t(w) * h * c) {
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) set(x, y, fill);
}

void Image::set(uint32_t x, uint32_t y, std::array<double, 4> v) {
  for (uint32_t c = 0; c < channels; ++c) at(x, y, c) = v[c];
}

// ---------------------------------------------------------------------------------------------
// Resources that die with the case.
struct Context::Owned {
  std::vector<rhi::Buffer> buffers;
  std::vector<rhi::Texture> textures;
  std::vector<rhi::Sampler> samplers;
  std::vector<rhi::Shader> shaders;
  std::vector<rhi::Pipeline> pipelines;
};

Context::Context(rhi::Device& device, std::filesystem::path outputDir, std::string caseName)
    : device_(device), outputDir_(std::move(outputDir)), caseName_(std::move(caseName)),
      owned_(std::make_unique<Owned>()) {}

Context::~Context() {
  // destroy() is safe at any time (the objects die when the GPU is done with them); a case that
  // already destroyed a handle itself makes destroy throw for the stale handle: ignore that.
  auto destroyAll = [this](auto& handles) {
    for (auto h : handles) {
      try {
        device_.destroy(h);
      } catch (const std::exception&) {
      }
    }
    handles.clear();
  };
  destroyAll(owned_->pipelines);
  destroyAll(owned_->shaders);
  destroyAll(owned_->samplers);
  destroyAll(owned_->textures);
  destroyAll(owned_->buffers);
}

std::string Context::backend() const { return device_.info().backend; }

void Context::skip(std::string reason) { throw SkipCase{std::move(reason)}; }

void Context::require(bool supported, std::string_view what) {
  if (!supported) skip("the device lacks " + std::string(what));
}

void Context::requireFormat(rhi::Format format, uint32_t formatCaps, std::string_view use) {
  const uint32_t have = caps().format(format);
  if ((have & formatCaps) != formatCaps)
    skip(std::string(rhi::formatInfo(format).name) + " is not supported as " + std::string(use));
}

rhi::Buffer Context::buffer(const rhi::BufferDesc& desc, std::span<const std::byte> data) {
  rhi::Buffer b = device_.createBuffer(desc, data);
  owned_->buffers.push_back(b);
  return b;
}

rhi::Texture Context::texture(const rhi::TextureDesc& desc) {
  rhi::Texture t = device_.createTexture(desc);
  owned_->textures.push_back(t);
  return t;
}

rhi::Sampler Context::sampler(const rhi::SamplerDesc& desc) {
  rhi::Sampler s = device_.createSampler(desc);
  owned_->samplers.push_back(s);
  return s;
}

rhi::Shader Context::shader(std::string_view file) {
  if (auto it = shaders_.find(file); it != shaders_.end()) return it->second;
  const shaders::Embedded& e = shaders::find(shaders::squall_conformance_shaders(), file);
  rhi::Shader s = device_.createShader(e.spirv(), std::string(file));
  owned_->shaders.push_back(s);
  shaders_.emplace(std::string(file), s);
  return s;
}

rhi::Pipeline Context::pipeline(const rhi::GraphicsPipelineDesc& desc) {
  rhi::Pipeline p = device_.createPipeline(desc);
  owned_->pipelines.push_back(p);
  return p;
}

rhi::Pipeline Context::pipeline(const rhi::ComputePipelineDesc& desc) {
  rhi::Pipeline p = device_.createPipeline(desc);
  owned_->pipelines.push_back(p);
  return p;
}

rhi::SubmitId Context::submitAndWait(rhi::CommandList&& commands) {
  rhi::SubmitId id = device_.submit(std::move(commands));
  device_.wait(id);
  return id;
}

// ---------------------------------------------------------------------------------------------
// Checks.
void Context::fail(std::string message) {
  failed_ = true;
  messages_.push_back(std::move(message));
}

void Context::note(std::string message) { messages_.push_back(std::move(message)); }

void Context::recordError(double error, std::string_view unit) {
  for (auto& [u, e] : errors_) {
    if (u == unit) {
      e = std::max(e, error);
      return;
    }
  }
  errors_.emplace_back(std::string(unit), error);
}

bool Context::check(bool ok, std::string_view what) {
  if (!ok) fail(std::string(what));
  return ok;
}

bool Context::expectEqual(uint64_t got, uint64_t expected, std::string_view what) {
  const double err = got > expected ? double(got - expected) : double(expected - got);
  recordError(err, "abs");
  if (got == expected) return true;
  fail(std::string(what) + ": got " + std::to_string(got) + ", expected " + std::to_string(expected));
  return false;
}

bool Context::expectNear(double got, double expected, double tolerance, std::string_view unit,
                         std::string_view what) {
  const double err = std::isnan(got) != std::isnan(expected) ? INFINITY
                     : std::isnan(got)                       ? 0
                                                             : std::abs(got - expected);
  recordError(err, unit);
  if (err <= tolerance) return true;
  fail(std::string(what) + ": got " + fmtDouble(got) + ", expected " + fmtDouble(expected) +
       " (error " + fmtDouble(err) + " " + std::string(unit) + " > " + fmtDouble(tolerance) + ")");
  return false;
}

bool Context::expectUlp(float got, float expected, uint32_t maxUlp, std::string_view what) {
  const double err = ulpDistance(got, expected);
  recordError(err, "ulp");
  if (err <= maxUlp) return true;
  fail(std::string(what) + ": got " + fmtDouble(got) + ", expected " + fmtDouble(expected) + " (" +
       fmtDouble(err) + " ulp > " + std::to_string(maxUlp) + ")");
  return false;
}

bool Context::expectBytes(std::span<const std::byte> got, std::span<const std::byte> expected,
                          std::string_view what) {
  recordOutput({.what = std::string(what), .bytes = std::vector<std::byte>(got.begin(), got.end())});
  if (got.size() != expected.size()) {
    fail(std::string(what) + ": got " + std::to_string(got.size()) + " bytes, expected " +
         std::to_string(expected.size()));
    return false;
  }
  size_t differing = 0;
  std::string first;
  for (size_t i = 0; i < got.size(); i += 4) {
    const size_t n = std::min<size_t>(4, got.size() - i);
    uint32_t g = 0, e = 0;
    std::memcpy(&g, got.data() + i, n);
    std::memcpy(&e, expected.data() + i, n);
    if (g == e) continue;
    if (++differing <= 8) {
      char line[96];
      std::snprintf(line, sizeof line, "\n  byte %zu: got 0x%08x, expected 0x%08x", i, g, e);
      first += line;
    }
  }
  recordError(double(differing), "words differing");
  if (differing == 0) return true;
  fail(std::string(what) + ": " + std::to_string(differing) + " of " + std::to_string((got.size() + 3) / 4) +
       " 32-bit words differ" + first);
  return false;
}

bool Context::expectError(const std::function<void()>& f, std::vector<std::string> mustMention,
                          std::string_view what) {
  try {
    f();
  } catch (const Error& e) {
    const std::string msg = e.what();
    std::string missing;
    for (const auto& m : mustMention)
      if (msg.find(m) == std::string::npos) missing += (missing.empty() ? "'" : ", '") + m + "'";
    if (missing.empty()) {
      note(std::string(what) + ": threw as expected: " + msg);
      return true;
    }
    fail(std::string(what) + ": the error does not name " + missing + ": " + msg);
    return false;
  } catch (const std::exception& e) {
    fail(std::string(what) + ": threw a std::exception that is not squall::Error: " + e.what());
    return false;
  }
  fail(std::string(what) + ": no squall::Error was thrown");
  return false;
}

Result Context::result() const {
  Result r;
  r.status = failed_ ? Status::Failed : Status::Passed;
  if (!errors_.empty()) {
    r.errorUnit = errors_.front().first;
    r.maxError = errors_.front().second;
  }
  std::string msg;
  for (const auto& m : messages_) msg += (msg.empty() ? "" : "\n") + m;
  for (size_t i = 1; i < errors_.size(); ++i)
    msg += (msg.empty() ? "" : "\n") + std::string("max error ") + fmtDouble(errors_[i].second) + " " +
           errors_[i].first;
  r.message = msg;
  r.artifacts = artifacts_;
  r.outputs = outputs_;
  return r;
}

std::string Context::recordOutput(Output output) {
  auto taken = [this](const std::string& name) {
    return std::any_of(outputs_.begin(), outputs_.end(), [&](const Output& o) { return o.what == name; });
  };
  const std::string base = output.what;
  for (int n = 2; taken(output.what); ++n) output.what = base + " #" + std::to_string(n);
  outputs_.push_back(std::move(output));
  return outputs_.back().what;
}

// ---------------------------------------------------------------------------------------------
Result runCase(const Case& c, rhi::Device& device, const std::filesystem::path& outputDir) {
  // Messages from before the case (device creation, a previous case's destruction) are reported
  // here rather than dropped: nothing the validation layer says goes unseen.
  std::vector<std::string> earlier = device.takeMessages();

  Result r;
  {
    Context ctx(device, outputDir, c.name);
    try {
      r = c.run(ctx);
    } catch (const SkipCase& s) {
      r = ctx.result();
      if (ctx.failed()) {
        r.message += "\n(then skipped: " + s.reason + ")";
      } else {
        r.status = Status::Skipped;
        r.message = s.reason;
      }
    } catch (const Error& e) {
      r = ctx.result();
      r.status = Status::Failed;
      r.message += (r.message.empty() ? "" : "\n") + std::string("squall::Error: ") + e.what();
    } catch (const std::exception& e) {
      r = ctx.result();
      r.status = Status::Failed;
      r.message += (r.message.empty() ? "" : "\n") + std::string("exception: ") + e.what();
    }
  }
  try {
    device.waitIdle();
  } catch (const std::exception& e) {
    r.status = Status::Failed;
    r.message += std::string("\nwaitIdle after the case threw: ") + e.what();
  }

  std::vector<std::string> messages = device.takeMessages();
  const auto& allow = validationAllowList();
  std::string rejected;
  size_t count = 0;
  auto consider = [&](const std::string& m, const char* when) {
    if (isAllowed(m, allow)) return;
    ++count;
    rejected += std::string("\n  ") + when + m;
  };
  for (const auto& m : earlier) consider(m, "(reported before the case started) ");
  for (const auto& m : messages) consider(m, "");
  if (count) {
    r.status = Status::Failed;
    r.message += (r.message.empty() ? "" : "\n") + std::to_string(count) +
                 " validation message(s) not in validation-allowlist.txt:" + rejected;
  }
  return r;
}

}  // namespace squall::conformance
