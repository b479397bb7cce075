#version 450
#extension GL_GOOGLE_include_directive : require
// A rain streak: drops refract the sky around them and catch a little sun; the profile is
// soft across the streak and fades toward its tail. Seen through the fog to the drop, when the
// frame has a fog volume: c T + L_fog, blended over the fogged radiance behind it (which is
// exactly the fog to the drop, then the drop over the fogged background).
layout(set = 2, binding = 0) uniform sampler3D fogIntegral;

#include "frame_common.glsl"
#include "fog_lookup.glsl"

layout(location = 0) in vec3 inUvAlpha;
layout(location = 0) out vec4 outColor;

void main() {
  float across = 1.0 - abs(inUvAlpha.x * 2.0 - 1.0);
  float along = 1.0 - inUvAlpha.y * 0.7;
  float alpha = clamp(inUvAlpha.z * across * along, 0.0, 1.0);
  vec3 radiance = frame.skyAmbient.rgb * kPi * 0.8 + frame.sunIlluminance.rgb * 0.06;
  if (frame.fogParams.x > 0.0) {
    vec4 f = fogAt(gl_FragCoord.xy * frame.outputSize.zw, linearDepth(gl_FragCoord.z));
    radiance = radiance * f.a + f.rgb;
  }
  outColor = vec4(radiance, alpha);
}
