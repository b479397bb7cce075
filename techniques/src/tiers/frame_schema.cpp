// The frame's tier keys. Every key declared here must also be given by tiers/current-gen.toml,
// the root tier: there are no defaults in code.
#include <squall/techniques/tiers.h>

namespace squall::techniques {

const TierSchema& frameSchema() {
  static const TierSchema schema = [] {
    TierSchema s;
    s.addFloat("output", "exposure", -16, 16, "exposure in stops (EV) before tone mapping: the scale is 2^exposure");

    s.addInt("shadow", "size", 256, 8192, "texels along each side of a shadow cascade");
    s.addInt("shadow", "cascades", 1, 4, "sun shadow cascades");
    s.addFloat("shadow", "distance", 10, 2000, "metres from the camera that the last cascade reaches");
    s.addEnum("shadow", "filter", {{.name = "hard"}, {.name = "pcf"}},
              "hard: one depth comparison; pcf: percentage-closer filtering over shadow.pcf_taps samples");
    s.addInt("shadow", "pcf_taps", 1, 16, "depth comparisons per pixel when shadow.filter is pcf");

    s.addEnum("lighting", "resolution", {{.name = "full"}, {.name = "half"}},
              "resolution of deferred lighting; half is upsampled depth-aware to full");

    s.addEnum("tonemap", "operator", {{.name = "aces"}, {.name = "reinhard"}}, "the curve from HDR to the output");

    // Both ways AC4 draws rain. The instanced path reads the drops from a storage buffer in the
    // vertex shader (drawIndexed with no vertex buffer). It only reads, so vertexStores is not needed.
    s.addEnum("rain", "draw",
              {{.name = "geometry-shader", .needs = {"geometryShader"}}, {.name = "instanced", .needs = {"storageBuffers"}}},
              "how rain drops are expanded to quads: by a geometry shader, or by indexed manual instancing");
    s.addInt("rain", "max_drops", 0, 1000000, "the most rain drops simulated and drawn at once");
    return s;
  }();
  return schema;
}

}  // namespace squall::techniques
