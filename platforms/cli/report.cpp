// `squall report`: every sweep the modules declare (squall/techniques/sweep.h), measured on each
// backend asked for: per point the time of the passes involved and of the frame, the memory, the
// error against the sweep's ground truth, and the frame's hard cases. Writes report.json after
// every point (a run that fails half way keeps what it measured, and the failure), one plot per
// sweep through gnuplot, and index.html.
#include <squall/backends.h>
#include <squall/conformance.h>
#include <squall/techniques/frame.h>
#include <squall/techniques/sky.h>
#include <squall/techniques/technique.h>
#include <squall/techniques/tiers.h>
#include <squall/truth_ao.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <functional>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "commands.h"
#include "frame_io.h"
#include "report_gi.h"

namespace squall::cli {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// A pixel's error is relative luminance, |Y - Y_truth| / (Y_truth + k), with Y the Rec. 709
// luminance of linear radiance and k = 1% of the truth's mean luminance (so that the darkest
// pixels, where nobody sees a difference, do not dominate). The perceptual threshold is a 2%
// change: about the Weber fraction of luminance discrimination in daylight (Blackwell, 1946).
constexpr double kDarkFloor = 0.01;
constexpr double kVisible = 0.02;
const char* const kErrorUnit = "relative luminance |Y - Y_truth| / (Y_truth + 1% of mean Y_truth)";

double luminance(const conformance::Image& im, size_t pixel) {
  const double* v = &im.values[pixel * 4];
  return 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
}

json radianceError(const conformance::Image& a, const conformance::Image& truth) {
  const size_t n = size_t(truth.width) * truth.height;
  double meanY = 0;
  for (size_t i = 0; i < n; ++i) meanY += luminance(truth, i);
  meanY /= double(n);
  std::vector<double> e(n);
  size_t beyond = 0;
  for (size_t i = 0; i < n; ++i) {
    const double yt = luminance(truth, i);
    e[i] = std::abs(luminance(a, i) - yt) / (yt + kDarkFloor * meanY + 1e-30);
    beyond += e[i] > kVisible;
  }
  double mean = 0;
  for (double x : e) mean += x;
  mean /= double(n);
  std::vector<double> sorted = e;
  const size_t k = std::min(n - 1, size_t(std::ceil(0.99 * double(n))) - 1);
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(k), sorted.end());
  return {{"mean", mean}, {"p99", sorted[k]}, {"beyond_threshold", double(beyond) / double(n)}};
}

// What a sweep point's frame gave: its times, memory and radiance (and, for SweepCompare::
// Reference, the product's R channel and the reference's values, one per pixel).
struct Measured {
  json point;
  conformance::Image radiance;
  std::vector<double> product, reference;
};

// The references SweepCompare::Reference names, computed from the scene, the camera, the size
// and the point's tier, independent of the screen (squall/truth_ao.h, Embree): one value per
// pixel, row 0 at the top. An unknown name is an error naming it.
constexpr uint32_t kReferenceRays = 256;  // per pixel: standard deviation at most 1 / (2 sqrt(256)) = 0.031
std::vector<double> referenceValues(const std::string& name, const techniques::Scene& scene,
                                    const techniques::ResolvedTier& tier, techniques::RenderSize size) {
  const truth::SceneTracer tracer(scene);
  if (name == "ray-traced obscurance")
    return truth::ambientReference(tracer, scene.camera, size, truth::AoReference::Obscurance,
                                   float(tier.getFloat("ao", "radius")), kReferenceRays);
  if (name == "ray-traced sky visibility")
    return truth::ambientReference(tracer, scene.camera, size, truth::AoReference::SkyVisibility, 0, kReferenceRays);
  if (name == "ray-traced sun bounce") {
    // The GI's indirect_diffuse R: the one-bounce irradiance of a white unit sun, de-normalized by
    // the frame's sun (the same sunSky the Renderer makes) and over pi.
    const techniques::SunSky sky = techniques::sunSky(scene.timeOfDay, scene.latitudeDegrees, scene.dayOfYear,
                                                      techniques::effectiveCloudCover(scene.weather.cloudCover, scene.weather.rain));
    const std::vector<glm::vec3> e = truth::bounceReference(tracer, scene.camera, size, sky.sunDirection, kReferenceRays);
    std::vector<double> out(e.size());
    for (size_t i = 0; i < e.size(); ++i) out[i] = double(e[i].r) * sky.sunIlluminance.r / 3.14159265358979;
    return out;
  }
  throw Error("squall report: a sweep names the reference \"" + name +
              "\", which the report does not know (it has \"ray-traced obscurance\", \"ray-traced sky visibility\" and "
              "\"ray-traced sun bounce\")");
}

// Mean and 99th percentile of |value - reference| over the pixels, in units of the reference's
// mean when relative; beyond threshold: more than 0.05.
json referenceError(const std::vector<double>& a, const std::vector<double>& ref, bool relative) {
  const size_t n = ref.size();
  std::vector<double> e(n);
  size_t beyond = 0;
  double mean = 0, unit = 0;
  for (double r : ref) unit += r / double(n);
  if (!relative || !(unit > 0)) unit = 1;
  for (size_t i = 0; i < n; ++i) {
    e[i] = std::abs(a[i] - ref[i]) / unit;
    beyond += e[i] > 0.05;
    mean += e[i];
  }
  mean /= double(n);
  const size_t k = std::min(n - 1, size_t(std::ceil(0.99 * double(n))) - 1);
  std::nth_element(e.begin(), e.begin() + std::ptrdiff_t(k), e.end());
  return {{"mean", mean}, {"p99", e[k]}, {"beyond_threshold", double(beyond) / double(n)}};
}

// Non-finite or negative radiance in a frame.
std::string badRadiance(const conformance::Image& im) {
  size_t nonFinite = 0, negative = 0;
  for (size_t i = 0; i < im.values.size(); ++i) {
    if (i % 4 == 3) continue;
    nonFinite += !std::isfinite(im.values[i]);
    negative += im.values[i] < 0;
  }
  if (!nonFinite && !negative) return "";
  return std::to_string(nonFinite) + " non-finite and " + std::to_string(negative) + " negative channel values";
}

struct Context {
  const ReportArgs& args;
  techniques::RenderSize size;
  json report;
  fs::path out;
  size_t done = 0, total = 0;

  void write() {
    const fs::path path = out / "report.json", tmp = out / "report.json.partial";
    {
      std::ofstream f(tmp);
      f << report.dump(1) << "\n";
      if (!f) throw Error(path.string() + ": cannot write");
    }
    fs::rename(tmp, path);
  }
};

std::unique_ptr<rhi::Device> deviceFor(const std::string& backend, unsigned threads) {
  if (!threads) return makeDevice(backend, "", false);
  const char* old = std::getenv("SQUALL_CPU_THREADS");
  const std::string saved = old ? old : "";
  setenv("SQUALL_CPU_THREADS", std::to_string(threads).c_str(), 1);
  auto d = makeDevice(backend, "", false);
  if (old) setenv("SQUALL_CPU_THREADS", saved.c_str(), 1);
  else unsetenv("SQUALL_CPU_THREADS");
  return d;
}

// The frame's hard cases (as in tests/frame/frame_test.cpp): looking straight down and up (a
// degenerate look-at up vector), the sun on the horizon, midnight (no shadow pass).
json hardCases(rhi::Device& device, const techniques::Scene& base, const techniques::ResolvedTier& tier,
               techniques::RenderSize size, bool& failed) {
  struct Case {
    const char* what;
    glm::vec3 position, target;
    float hour;
  };
  const techniques::Camera c = base.camera;
  const Case cases[] = {
      {"straight down", c.position + glm::vec3(0, 30, 0), c.position, base.timeOfDay},
      {"straight up", c.position, c.position + glm::vec3(0, 50, 0), base.timeOfDay},
      {"sun on the horizon", c.position, c.target, 5.25f},
      {"midnight", c.position, c.target, 0.0f},
  };
  json out = json::array();
  for (const Case& k : cases) {
    techniques::Scene scene = base;
    scene.camera.position = k.position;
    scene.camera.target = k.target;
    scene.timeOfDay = k.hour;
    techniques::Renderer r(device, scene, tier, size, {.keepRadiance = true});
    r.render();
    const std::string bad = badRadiance(conformance::decodeImage(r.readRadiance()));
    failed = failed || !bad.empty();
    out.push_back({{"case", k.what}, {"ok", bad.empty()}, {"detail", bad}});
  }
  return out;
}

Measured measure(Context& ctx, const techniques::Sweep& sweep, const techniques::SweepPoint& p,
                 const std::string& backend, bool isTruth) {
  ++ctx.done;
  std::fprintf(stderr, "squall report: [%zu/%zu] %s on %s: %s%s\n", ctx.done, ctx.total, sweep.name.c_str(),
               backend.c_str(), p.label.c_str(), isTruth ? " (ground truth)" : "");
  Measured m;
  m.point = {{"backend", backend}, {"label", p.label}, {"sets", p.sets}, {"truth", isTruth}};
  if (p.cpuThreads) m.point["cpu_threads"] = p.cpuThreads;
  auto device = deviceFor(backend, p.cpuThreads);
  m.point["device"] = device->info().deviceName;
  techniques::ResolvedTier tier;
  try {
    tier = techniques::resolveTier(techniques::frameSchema(), sweep.baseTier, p.sets, device->caps());
  } catch (const Error& e) {
    m.point["status"] = "skipped";
    m.point["reason"] = e.what();
    return m;
  }
  techniques::Scene scene = makeScene(ctx.args.scene, -1, sweep.rain);
  if (sweep.fog) scene.weather.fog = *sweep.fog;
  if (sweep.wetness) scene.weather.wetness = *sweep.wetness;
  if (sweep.bakeProbes) {
    std::string file = sweep.name + "-" + p.label + "-" + backend + ".sqgi";
    for (char& ch : file)
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '-') ch = '_';
    scene.probeFile = ctx.out / file;
    m.point["bake_ms"] = bakeAroundCamera(*device, scene, tier, scene.probeFile);
  }
  const bool timestamps = device->caps().timestamps;
  techniques::Renderer r(*device, scene, tier, ctx.size, {.keepRadiance = true});
  r.render(1.0f / 60, timestamps);  // warm-up: pipelines compiled, targets allocated
  std::vector<double> frameMs, costMs;
  std::map<std::string, std::vector<double>> passMs;
  for (int f = 0; f < ctx.args.frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    r.render(1.0f / 60, timestamps);
    frameMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    double cost = 0;
    for (const auto& t : r.timings()) {
      passMs[t.pass].push_back(t.ns * 1e-6);
      if (std::find(sweep.passes.begin(), sweep.passes.end(), t.pass) != sweep.passes.end()) cost += t.ns * 1e-6;
    }
    costMs.push_back(cost);
  }
  json passes = json::object();
  for (const auto& [name, ms] : passMs) passes[name] = median(ms);
  uint64_t bytes = r.graph().allocatedBytes();
  for (const auto& [name, t] : r.techniques()) bytes += t->bytes();
  m.point["frame_ms"] = median(frameMs);
  // The cost: the sweep's passes' device time, or the frame's wall time when it names none
  // or the device has no timestamps.
  m.point["cost_ms"] = sweep.passes.empty() || !timestamps ? median(frameMs) : median(costMs);
  m.point["cost_is"] = sweep.passes.empty() || !timestamps ? "frame wall time" : "device time of the sweep's passes";
  m.point["pass_ms"] = passes;
  m.point["bytes"] = bytes;
  m.radiance = conformance::decodeImage(r.readRadiance());
  if (sweep.compare == techniques::SweepCompare::Reference) {
    rhi::Texture kept;
    for (const auto& [name, t] : r.techniques())
      if (!kept) kept = t->keptProduct(sweep.product);
    if (!kept) throw Error("no module of this frame keeps the product \"" + sweep.product + "\"");
    const conformance::Image image = conformance::decodeImage(device->readTexture(kept));
    for (size_t i = 0; i < size_t(image.width) * image.height; ++i) m.product.push_back(image.values[i * image.channels]);
    m.reference = referenceValues(sweep.reference, scene, tier, ctx.size);
    if (image.width != ctx.size.width || image.height != ctx.size.height) {
      // A half-resolution product: its pixel p read the G-buffer at 2p; the reference there.
      if (image.width != (ctx.size.width + 1) / 2 || image.height != (ctx.size.height + 1) / 2)
        throw Error("the product \"" + sweep.product + "\" is " + std::to_string(image.width) + "x" +
                    std::to_string(image.height) + ", neither the frame's size nor half of it");
      std::vector<double> at(m.product.size());
      for (size_t i = 0; i < at.size(); ++i)
        at[i] = m.reference[(i / image.width) * 2 * ctx.size.width + (i % image.width) * 2];
      m.reference = std::move(at);
    }
    m.point["error"] = referenceError(m.product, m.reference, sweep.relativeError);
    if (sweep.relativeError) m.point["error_unit"] = "|value - reference| / the reference's mean over the pixels";
  }
  bool failed = false;
  if (const std::string bad = badRadiance(m.radiance); !bad.empty()) {
    failed = true;
    m.point["frame_radiance"] = bad;
  }
  if (!isTruth) m.point["hard_cases"] = hardCases(*device, scene, tier, ctx.size, failed);
  m.point["status"] = failed ? "failed" : "measured";
  return m;
}

void compare(const techniques::Sweep& sweep, Measured& m, const conformance::Image& truth) {
  if (m.point["status"] == "skipped" || sweep.compare == techniques::SweepCompare::None ||
      sweep.compare == techniques::SweepCompare::Reference)  // measured against its reference in measure()
    return;
  if (sweep.compare == techniques::SweepCompare::Exact) {
    size_t differing = 0;
    for (size_t i = 0; i < truth.values.size(); ++i) differing += m.radiance.values[i] != truth.values[i];
    m.point["error"] = {{"differing_values", differing}};
    if (differing) {
      m.point["status"] = "failed";
      m.point["reason"] = std::to_string(differing) + " radiance values differ from the ground truth's (exact required)";
    }
    return;
  }
  m.point["error"] = radianceError(m.radiance, truth);
}

std::string jsonNumber(const json& v, int digits = 3) {
  if (!v.is_number()) return "-";
  char text[32];
  const double x = v.get<double>();
  if (std::abs(x) >= std::pow(10.0, digits)) std::snprintf(text, sizeof text, "%.0f", x);  // 1598, not 1.6e+03
  else std::snprintf(text, sizeof text, "%.*g", digits, x);
  return text;
}

bool haveGnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

// One PNG per sweep: error against cost, one series per backend, each point labelled; for a
// time-only sweep, cost per point. Log axes where the values span more than a factor 10.
std::string plot(const json& sweep, const fs::path& out) {
  const std::string name = sweep["name"];
  const bool timeOnly = sweep["compare"] != "radiance" && sweep["compare"] != "reference";
  std::map<std::string, std::vector<const json*>> byBackend;
  for (const json& p : sweep["points"])
    if (p["status"] != "skipped" && !(p.value("truth", false) && !timeOnly)) byBackend[p["backend"]].push_back(&p);
  if (byBackend.empty()) return "";
  const fs::path data = out / (name + ".dat"), script = out / (name + ".gp"), png = name + ".png";
  double xlo = 1e300, xhi = 0, ylo = 1e300, yhi = 0;
  {
    std::ofstream d(data);
    for (const auto& [backend, points] : byBackend) {
      d << "# " << backend << "\n";
      int i = 0;
      for (const json* p : points) {
        const double cost = (*p)["cost_ms"];
        const double err = timeOnly ? 0.0 : double((*p)["error"]["mean"]);
        if (timeOnly) d << i++ << " " << cost << " \"" << std::string((*p)["label"]) << "\"\n";
        else d << cost << " " << err << " \"" << std::string((*p)["label"]) << "\"\n";
        xlo = std::min(xlo, cost), xhi = std::max(xhi, cost);
        if (err > 0) ylo = std::min(ylo, err), yhi = std::max(yhi, err);
      }
      d << "\n\n";
    }
  }
  std::ofstream g(script);
  g << "set terminal pngcairo size 720,440 font 'sans,10'\nset output '" << (out / png).string() << "'\n";
  g << "set title '" << name << "' noenhanced\nset key outside right top\nset grid\nset format y '%g'\n";
  g << "set offsets graph 0.08, graph 0.08, graph 0.12, graph 0.05\n";
  if (timeOnly) {
    g << "set xlabel 'point'\nset ylabel 'cost (ms)'\nset xtics 1\n";
    if (xhi > 10 * xlo && xlo > 0) g << "set logscale y\n";
  } else {
    g << "set xlabel '" << std::string(sweep["cost_is_label"]) << " (ms)'\nset ylabel '"
      << (sweep["compare"] == "reference" ? "mean |value - reference|" : "mean error (relative luminance)") << "'\n";
    if (xhi > 10 * xlo && xlo > 0) g << "set logscale x\n";
    if (yhi > 10 * ylo && ylo > 0) g << "set logscale y\n";
  }
  g << "plot ";
  int index = 0;
  for (const auto& [backend, points] : byBackend) {
    if (index) g << ", \\\n     ";
    g << "'" << data.string() << "' index " << index << " using 1:2 with linespoints lw 2 pt 7 title '" << backend
      << "', '' index " << index << " using 1:2:3 with labels offset 0,1 notitle";
    ++index;
  }
  g << "\n";
  g.close();
  const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
  if (std::system(cmd.c_str()) != 0) return "";
  return png.string();
}

void writeHtml(const json& report, const fs::path& out) {
  std::ostringstream h;
  h << "<!doctype html><html><head><meta charset='utf-8'><title>squall report</title><style>"
       "body{font-family:sans-serif;margin:2em;max-width:1100px}table{border-collapse:collapse;margin:1em 0}"
       "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}"
       "td.l{text-align:left}tr.failed td{background:#f4c7c3;color:#900}tr.skipped td{color:#888}"
       "tr.truth td{font-weight:bold}</style></head><body>\n";
  h << "<h1>squall report</h1><p>" << std::string(report["machine"]["cpu"]) << ", " << report["machine"]["threads"]
    << " hardware threads; scene " << std::string(report["scene"]) << ", " << std::string(report["size"])
    << ", median of " << report["frames"] << " frames. Error: " << kErrorUnit << "; beyond threshold: more than "
    << kVisible * 100 << "%.</p>\n";
  for (const json& s : report["sweeps"]) {
    h << "<h2>" << std::string(s["name"]) << "</h2><p>" << std::string(s["description"]) << ". Base tier "
      << std::string(s["base_tier"]) << ". Ground truth: " << std::string(s["truth_note"]) << ".</p>\n";
    if (s.contains("plot")) h << "<img src='" << std::string(s["plot"]) << "' alt='" << std::string(s["name"]) << "'>\n";
    else if (s.contains("plot_missing")) h << "<p><em>No plot: " << std::string(s["plot_missing"]) << "</em></p>\n";
    h << "<table><tr><th>backend</th><th>point</th><th>cost ms</th><th>frame ms</th><th>MiB</th><th>mean err</th>"
         "<th>p99 err</th><th>&gt; threshold</th><th class=l>status</th></tr>\n";
    for (const json& p : s["points"]) {
      const std::string status = p["status"];
      const bool truth = p.value("truth", false);
      h << "<tr class='" << (truth ? "truth " : "") << status << "'><td class=l>" << std::string(p["backend"])
        << "</td><td class=l>" << std::string(p["label"]) << (truth ? " (truth)" : "") << "</td><td>"
        << jsonNumber(p.value("cost_ms", json())) << "</td><td>" << jsonNumber(p.value("frame_ms", json())) << "</td><td>"
        << (p.contains("bytes") ? jsonNumber(json(double(p["bytes"]) / (1 << 20))) : "-") << "</td>";
      const json e = p.value("error", json::object());
      if (e.contains("mean"))
        h << "<td>" << jsonNumber(e["mean"]) << "</td><td>" << jsonNumber(e["p99"]) << "</td><td>"
          << jsonNumber(json(double(e["beyond_threshold"]) * 100)) << "%</td>";
      else if (e.contains("differing_values"))
        h << "<td colspan=3>" << e["differing_values"] << " values differ</td>";
      else
        h << "<td colspan=3>-</td>";
      std::string detail = status;
      if (p.contains("reason")) detail += ": " + std::string(p["reason"]);
      if (p.contains("frame_radiance")) detail += ": frame: " + std::string(p["frame_radiance"]);
      for (const json& c : p.value("hard_cases", json::array()))
        if (!c["ok"].get<bool>()) detail += "; " + std::string(c["case"]) + ": " + std::string(c["detail"]);
      h << "<td class=l>" << detail << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  h << "</body></html>\n";
  std::ofstream f(out / "index.html");
  f << h.str();
  if (!f) throw Error((out / "index.html").string() + ": cannot write");
}

std::string cpuModel() {
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

const char* compareName(techniques::SweepCompare c) {
  switch (c) {
    case techniques::SweepCompare::Radiance: return "radiance";
    case techniques::SweepCompare::Exact: return "exact";
    case techniques::SweepCompare::None: return "none";
    case techniques::SweepCompare::Reference: return "reference";
    case techniques::SweepCompare::ProbeIrradiance: return "probe irradiance";
  }
  return "?";
}

}  // namespace

// A probe sweep (report_gi.cpp) on one backend: the Embree truth, then each point's bake.
void probeSweep(Context& ctx, const techniques::Sweep& s, const std::string& backend,
                const std::function<void(json&)>& record) {
  const techniques::Scene scene = makeScene(ctx.args.scene, -1);
  auto device = deviceFor(backend, 0);
  std::optional<ProbeSweepTruth> truth;
  for (const techniques::SweepPoint* p : [&] {
         std::vector<const techniques::SweepPoint*> v = {&s.truth};
         for (const auto& q : s.points) v.push_back(&q);
         return v;
       }()) {
    const bool isTruth = p == &s.truth;
    ++ctx.done;
    std::fprintf(stderr, "squall report: [%zu/%zu] %s on %s: %s%s\n", ctx.done, ctx.total, s.name.c_str(), backend.c_str(),
                 p->label.c_str(), isTruth ? " (ground truth)" : "");
    json point = {{"backend", backend}, {"label", p->label}, {"sets", p->sets}, {"truth", isTruth},
                  {"device", device->info().deviceName}};
    try {
      const techniques::ResolvedTier tier = techniques::resolveTier(techniques::frameSchema(), s.baseTier, p->sets, device->caps());
      if (!truth) {
        const auto basis = techniques::gi::basisNamed(tier.getEnum("gi", "basis"));
        truth = probeTruth(scene, basis, uint32_t(tier.getInt("gi", "bounces")), tier.getEnum("gi", "sky") == "probes");
      }
      if (isTruth) {
        point.update({{"cost_ms", truth->msPerProbe},
                      {"cost_is", "Embree time per probe (4096 paths per direction, 3 hours, all cores)"},
                      {"probes", truth->cells.size()},
                      {"reference_noise", truth->noise},
                      {"error", {{"mean", 0.0}, {"p99", 0.0}, {"beyond_threshold", 0.0}}},
                      {"status", "measured"}});
      } else if (!device->caps().compute || !device->caps().storageBuffers) {
        point.update({{"status", "skipped"}, {"reason", "no compute or storage buffers (the bake's convolution)"}});
      } else {
        point.update(probePoint(*device, scene, tier, *truth));
      }
    } catch (const std::exception& e) {
      point.update({{"status", "failed"}, {"reason", e.what()}});
    }
    record(point);
  }
}

int report(const ReportArgs& a) {
  // Everything is checked before anything runs: the size, the frames, the sweeps, the backends,
  // every key a sweep sets, the output folder.
  const techniques::RenderSize size = parseSize(a.size);
  if (a.frames < 1) throw Error("--frames " + std::to_string(a.frames) + ": at least one frame");
  const std::vector<techniques::Sweep> all = techniques::builtinSweeps();
  std::vector<const techniques::Sweep*> sweeps;
  for (const std::string& name : a.sweeps) {
    auto it = std::find_if(all.begin(), all.end(), [&](const techniques::Sweep& s) { return s.name == name; });
    if (it == all.end()) {
      std::string known;
      for (const auto& s : all) known += (known.empty() ? "" : ", ") + s.name;
      throw Error("--sweep " + name + ": no such sweep; the modules declare " + known);
    }
    sweeps.push_back(&*it);
  }
  if (a.sweeps.empty())
    for (const auto& s : all) sweeps.push_back(&s);
  const std::vector<std::string> builtin = builtinBackends();
  const std::vector<std::string> backends = a.backends.empty() ? builtin : a.backends;
  for (const std::string& b : backends)
    if (std::find(builtin.begin(), builtin.end(), b) == builtin.end()) {
      std::string known;
      for (const auto& k : builtin) known += (known.empty() ? "" : ", ") + k;
      throw Error("--backend " + b + ": unknown backend; built in: " + known);
    }
  for (const techniques::Sweep* s : sweeps) {
    std::vector<const techniques::SweepPoint*> points = {&s->truth};
    for (const auto& p : s->points) points.push_back(&p);
    for (const techniques::SweepPoint* p : points)
      for (const std::string& set : p->sets) {
        const size_t dot = set.find('.'), eq = set.find('=');
        if (dot == std::string::npos || eq == std::string::npos || eq < dot ||
            !techniques::frameSchema().find(set.substr(0, dot), set.substr(dot + 1, eq - dot - 1)))
          throw Error("sweep " + s->name + ", point " + p->label + ": \"" + set + "\" sets no key of the frame's schema");
      }
  }
  const fs::path out = a.out;
  {
    std::error_code ec;
    fs::create_directories(out, ec);
    std::ofstream probe(out / ".write-test");
    if (ec || !probe) throw Error("--out " + out.string() + ": cannot write there" + (ec ? ": " + ec.message() : ""));
    probe.close();
    fs::remove(out / ".write-test", ec);
  }

  Context ctx{a, size, json::object(), out};
  ctx.report = {{"machine", {{"cpu", cpuModel()}, {"threads", std::thread::hardware_concurrency()}}},
                {"scene", a.scene.empty() ? "built-in town" : a.scene},
                {"size", a.size},
                {"frames", a.frames},
                {"error_unit", kErrorUnit},
                {"threshold", kVisible},
                {"sweeps", json::array()}};
  for (const techniques::Sweep* s : sweeps)
    for (const std::string& b : backends)
      if (s->backends.empty() || std::count(s->backends.begin(), s->backends.end(), b))
        ctx.total += (s->compare == techniques::SweepCompare::None ? 0 : 1) + s->points.size();

  bool anyFailed = false;
  for (const techniques::Sweep* s : sweeps) {
    json entry = {{"name", s->name},
                  {"description", s->description},
                  {"base_tier", s->baseTier},
                  {"truth_note", s->truthNote},
                  {"compare", compareName(s->compare)},
                  {"passes", s->passes},
                  {"cost_is_label", s->passes.empty() ? "frame wall time" : "device time of its passes"},
                  {"points", json::array()}};
    ctx.report["sweeps"].push_back(entry);
    json& points = ctx.report["sweeps"].back()["points"];
    for (const std::string& backend : backends) {
      if (!s->backends.empty() && !std::count(s->backends.begin(), s->backends.end(), backend)) continue;
      auto record = [&](Measured& m) {
        anyFailed = anyFailed || m.point["status"] == "failed";
        points.push_back(m.point);
        ctx.write();
      };
      if (s->compare == techniques::SweepCompare::ProbeIrradiance) {
        probeSweep(ctx, *s, backend, [&](json& p) {
          Measured m{p, {}};
          record(m);
        });
        continue;
      }
      Measured truth;  // a time-only sweep has none to measure
      if (s->compare != techniques::SweepCompare::None) try {
        truth = measure(ctx, *s, s->truth, backend, true);
        if (s->compare != techniques::SweepCompare::None && s->compare != techniques::SweepCompare::Reference &&
            truth.point["status"] == "measured")
          truth.point["error"] = s->compare == techniques::SweepCompare::Exact
                                     ? json{{"differing_values", 0}}
                                     : radianceError(truth.radiance, truth.radiance);  // 0 by construction: the check of the metric
      } catch (const std::exception& e) {
        truth.point = {{"backend", backend}, {"label", s->truth.label}, {"truth", true}, {"status", "failed"}, {"reason", e.what()}};
      }
      if (!truth.point.is_null()) record(truth);
      for (const techniques::SweepPoint& p : s->points) {
        Measured m;
        try {
          m = measure(ctx, *s, p, backend, false);
          // A Reference sweep's points were compared with the reference in measure().
          if (s->compare != techniques::SweepCompare::None && s->compare != techniques::SweepCompare::Reference) {
            if (!truth.radiance.values.empty()) compare(*s, m, truth.radiance);
            else if (m.point["status"] != "skipped") m.point["reason"] = "no ground truth on this backend: not compared";
          }
        } catch (const std::exception& e) {
          m.point = {{"backend", backend}, {"label", p.label}, {"sets", p.sets}, {"status", "failed"}, {"reason", e.what()}};
        }
        record(m);
      }
    }
  }

  // Plots, then the page.
  const bool gnuplot = haveGnuplot();
  for (json& s : ctx.report["sweeps"]) {
    if (!gnuplot) {
      s["plot_missing"] = "gnuplot is not installed (Debian: gnuplot-nox); report.json has every figure";
      continue;
    }
    const std::string png = plot(s, out);
    if (png.empty()) s["plot_missing"] = "nothing to plot, or gnuplot failed (see the .gp script beside report.json)";
    else s["plot"] = png;
  }
  ctx.write();
  writeHtml(ctx.report, out);
  if (!gnuplot) std::fprintf(stderr, "squall report: gnuplot is not installed (Debian: gnuplot-nox): no plots\n");
  std::printf("wrote %s and %s (%zu points)\n", (out / "report.json").string().c_str(),
              (out / "index.html").string().c_str(), ctx.done);
  return anyFailed ? 1 : 0;
}

}  // namespace squall::cli
