// squall::truth against the maths of each case: the hits on an axis-aligned box, the moments of
// the hemisphere distributions, the cosine-weighted sky visibility of a floor point beside an
// infinitely tall and long wall (exactly 1/2), and bad input.
#include <gtest/gtest.h>
#include <squall/rhi/types.h>
#include <squall/truth.h>
#include <squall/truth_ao.h>

#include <atomic>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <stdexcept>
#include <vector>

namespace squall::truth {
namespace {

using techniques::Mesh;
using techniques::Scene;
using techniques::Vertex;

// A quad (two counter-clockwise triangles seen from +normal) with corners a, b, c, d in order.
Mesh quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, uint32_t material = 0) {
  const glm::vec3 n = glm::normalize(glm::cross(b - a, d - a));
  Mesh m;
  m.name = "quad";
  m.vertices = {{a, n, {0, 0}}, {b, n, {1, 0}}, {c, n, {1, 1}}, {d, n, {0, 1}}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.material = material;
  return m;
}

Scene sceneOf(std::vector<Mesh> meshes) {
  Scene s;
  s.name = "test";
  s.materials.resize(2);
  s.materials[1].baseColor = glm::vec4(0.25f, 0.5f, 0.75f, 1);
  for (uint32_t i = 0; i < meshes.size(); ++i) s.instances.push_back({.mesh = i});
  s.meshes = std::move(meshes);
  return s;
}

// The floor y = 0 seen from above (normal +y), 2 m square about the origin.
Mesh floorQuad(float half = 1) {
  return quad({-half, 0, half}, {half, 0, half}, {half, 0, -half}, {-half, 0, -half});
}

TEST(Tracer, HitsTheFloorWithItsDistanceNormalAndUv) {
  const Scene s = sceneOf({floorQuad()});
  const SceneTracer tracer(s);
  EXPECT_EQ(tracer.triangleCount(), 2u);
  const auto hit = tracer.intersect({0.5f, 2, 0.5f}, {0, -1, 0});
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 2, 1e-5);
  EXPECT_NEAR(glm::length(hit->position - glm::vec3(0.5f, 0, 0.5f)), 0, 1e-5);
  EXPECT_NEAR(hit->geometricNormal.y, 1, 1e-6);
  EXPECT_NEAR(hit->shadingNormal.y, 1, 1e-6);
  EXPECT_TRUE(hit->frontFace);
  // uv runs 0..1 from corner a (-1, 0, 1) to c (1, 0, -1): (0.5, 0.5) world is (0.75, 0.25).
  EXPECT_NEAR(hit->uv.x, 0.75f, 1e-5);
  EXPECT_NEAR(hit->uv.y, 0.25f, 1e-5);
  // From below: the back face, the normal still the front's.
  const auto below = tracer.intersect({0.5f, -1, 0.5f}, {0, 1, 0});
  ASSERT_TRUE(below);
  EXPECT_FALSE(below->frontFace);
  EXPECT_NEAR(below->geometricNormal.y, 1, 1e-6);
  // Beyond the edge, and beyond tMax: nothing.
  EXPECT_FALSE(tracer.intersect({1.5f, 2, 0}, {0, -1, 0}));
  EXPECT_FALSE(tracer.intersect({0, 2, 0}, {0, -1, 0}, 0, 1.9f));
  EXPECT_TRUE(tracer.occluded({0, 2, 0}, {0, -1, 0}, 0, 2.1f));
  EXPECT_FALSE(tracer.occluded({0, 2, 0}, {0, -1, 0}, 0, 1.9f));
}

TEST(Tracer, TransformsInstancesAndNormals) {
  Scene s = sceneOf({floorQuad()});
  // Scaled 3x in x and stood up: rotated 90 degrees about z, so the floor's normal becomes -x.
  s.instances[0].transform = glm::rotate(glm::mat4(1), glm::radians(90.0f), glm::vec3(0, 0, 1)) *
                             glm::scale(glm::mat4(1), glm::vec3(3, 1, 1));
  s.meshes[0].material = 1;
  const SceneTracer tracer(s);
  const auto hit = tracer.intersect({-5, 2.5f, 0}, {1, 0, 0});
  ASSERT_TRUE(hit) << "the scaled quad reaches y = 3";
  EXPECT_NEAR(hit->t, 5, 1e-5);
  EXPECT_NEAR(hit->geometricNormal.x, -1, 1e-5);
  EXPECT_NEAR(hit->shadingNormal.x, -1, 1e-5);
  EXPECT_TRUE(hit->frontFace);
  EXPECT_EQ(hit->material, 1u);
  const glm::vec3 a = tracer.albedo(*hit);
  EXPECT_FLOAT_EQ(a.x, 0.25f);
  EXPECT_FLOAT_EQ(a.z, 0.75f);
}

TEST(Tracer, AlbedoDecodesSrgbTexturesBilinearly) {
  Scene s = sceneOf({floorQuad()});
  // 2x1 texture: sRGB 188 (linear 0.50289) and 0 (linear 0); bilinear halfway is their mean.
  s.textures.push_back({.name = "t", .width = 2, .height = 1, .rgba8 = {188, 188, 188, 255, 0, 0, 0, 255}});
  s.materials[0].baseColorTexture = 0;
  const SceneTracer tracer(s);
  Hit h;
  h.material = 0;
  h.uv = {0.25f, 0.5f};  // the first texel's centre
  EXPECT_NEAR(tracer.albedo(h).x, std::pow((188 / 255.0 + 0.055) / 1.055, 2.4), 1e-5);
  h.uv = {0.5f, 0.5f};  // between the centres
  EXPECT_NEAR(tracer.albedo(h).x, 0.5 * std::pow((188 / 255.0 + 0.055) / 1.055, 2.4), 1e-5);
}

// A floor point at distance d from the foot of a wall x = 0 (tall and long: 10 km) sees half the
// sky, cosine-weighted, whatever d is: the wall's plane cuts the hemisphere through its pole.
TEST(Tracer, FloorBesideAnInfiniteWallSeesHalfTheSky) {
  const float big = 1e4f;
  const Scene s = sceneOf({quad({0, 0, big}, {0, 0, -big}, {0, big, -big}, {0, big, big})});
  const SceneTracer tracer(s);
  for (float d : {0.05f, 1.0f, 20.0f}) {
    const int n = 40000;
    int open = 0;
    Rng rng(7);
    for (int i = 0; i < n; ++i) {
      const glm::vec3 dir = cosineHemisphere({0, 1, 0}, rng.uniform(), rng.uniform());
      open += tracer.occluded({d, 0, 0}, dir, 1e-4f) ? 0 : 1;
    }
    // Binomial: sigma = sqrt(0.25 / n) = 0.0025; 4 sigma.
    EXPECT_NEAR(open / double(n), 0.5, 0.01) << "d = " << d;
  }
}

// The sun's bounce seen through a view (bounceReference): a camera under a 1 m panel facing down,
// 10 m above a floor of albedo 0.5 (material 1's red channel: 0.25) as large as the sun's
// shadow allows to ignore: the panel sees the floor fill its hemisphere, E = rho (n . l) (the
// floor's radiance rho / pi (n . l) times pi), less the panel's own shadow on the floor, which it
// sees under a cosine-weighted fraction of about A / (pi H^2) = 0.3%. Pixels beyond the panel see
// sky: 0. A normal left on the panel's back side would see nothing (0), a sun from below too.
TEST(Tracer, BounceReferenceUnderAPanelAboveALitFloorIsRhoCosine) {
  const float h = 10;
  Scene s = sceneOf({quad({-500, 0, 500}, {500, 0, 500}, {500, 0, -500}, {-500, 0, -500}, 1),
                     quad({-0.5f, h, -0.5f}, {0.5f, h, -0.5f}, {0.5f, h, 0.5f}, {-0.5f, h, 0.5f})});
  const SceneTracer tracer(s);
  const glm::vec3 sun = glm::normalize(glm::vec3(0.3f, 0.9f, 0.1f));
  techniques::Camera cam;
  cam.position = {0, 5, 0};
  cam.target = {0, 10, 0};
  cam.fovYDegrees = 5;  // every pixel on the panel (half width atan(0.5 / 5) = 5.7 degrees)
  cam.nearPlane = 0.1f;
  double noise = 0;
  const std::vector<glm::vec3> e = bounceReference(tracer, cam, {8, 8}, sun, 4096, &noise);
  const float want = 0.25f * sun.y;
  EXPECT_LT(noise, 0.01 * want);
  for (size_t i = 0; i < e.size(); ++i) {
    EXPECT_NEAR(e[i].r, want, 0.008 * want + 4 * noise) << "pixel " << i;
    EXPECT_NEAR(e[i].g / e[i].r, 2.0f, 1e-4f) << "pixel " << i;  // material 1: 0.25, 0.5, 0.75
  }
  cam.fovYDegrees = 60;  // the corners see past the panel, into the sky
  const std::vector<glm::vec3> wide = bounceReference(tracer, cam, {8, 8}, sun, 64);
  EXPECT_EQ(wide[0], glm::vec3(0));
  EXPECT_GT(wide[3 * 8 + 3].r, 0.9f * want);
}

TEST(Sampling, HemisphereMomentsMatchTheirClosedForms) {
  // E[cos] is 2/3 under the cosine-weighted pdf (int cos^2 / pi) and 1/2 under the uniform one.
  const glm::vec3 n = glm::normalize(glm::vec3(0.3f, -0.8f, 0.52f));
  Rng rng(11);
  double cosW = 0, uni = 0, below = 0;
  const int count = 200000;
  for (int i = 0; i < count; ++i) {
    const glm::vec3 a = cosineHemisphere(n, rng.uniform(), rng.uniform());
    const glm::vec3 b = uniformHemisphere(n, rng.uniform(), rng.uniform());
    EXPECT_NEAR(glm::length(a), 1, 1e-5);
    cosW += glm::dot(a, n);
    uni += glm::dot(b, n);
    below += (glm::dot(a, n) < -1e-6f) + (glm::dot(b, n) < -1e-6f);
  }
  EXPECT_NEAR(cosW / count, 2.0 / 3.0, 3e-3);
  EXPECT_NEAR(uni / count, 0.5, 3e-3);
  EXPECT_EQ(below, 0);
  glm::vec3 t, b;
  for (glm::vec3 axis : {n, glm::vec3(0, 0, -1), glm::vec3(0, 0, 1)}) {
    orthonormalBasis(axis, t, b);
    EXPECT_NEAR(glm::dot(t, b), 0, 1e-6);
    EXPECT_NEAR(glm::length(glm::cross(t, b) - axis), 0, 1e-5);
  }
}

TEST(Sampling, RngIsDeterministicAndUniform) {
  Rng a(42, 3), b(42, 3), c(43, 3);
  bool differs = false;
  double sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const float x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    differs |= x != c.uniform();
    ASSERT_GE(x, 0.0f);
    ASSERT_LT(x, 1.0f);
    sum += x;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / 100000, 0.5, 4e-3);
}

TEST(Sampling, ParallelForVisitsEachIndexOnceAndRethrows) {
  std::vector<std::atomic<int>> seen(1000);
  parallelFor(seen.size(), [&](size_t i) { seen[i]++; });
  for (auto& s : seen) ASSERT_EQ(s.load(), 1);
  EXPECT_THROW(parallelFor(100, [](size_t i) { if (i == 37) throw std::runtime_error("37"); }), std::runtime_error);
}

TEST(Tracer, RefusesAnIndexBeyondTheVertices) {
  Scene s = sceneOf({floorQuad()});
  s.meshes[0].indices[4] = 9;
  try {
    SceneTracer tracer(s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mesh 'quad': index 9"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace squall::truth
