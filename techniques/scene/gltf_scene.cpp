// glTF 2.0 (.gltf, .glb) to a Scene, through tinygltf (Debian's shared library, which carries
// the implementation and stb_image: no TINYGLTF_IMPLEMENTATION here, and its default macros).
#include "scene_internal.h"

#include <squall/rhi/types.h>

#include <tiny_gltf.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace squall::techniques::detail {
namespace {

std::string quoted(const std::string& name, const char* kind, int index) {
  return name.empty() ? std::string(kind) + " " + std::to_string(index) : std::string(kind) + " \"" + name + "\"";
}

// tinygltf's messages, one line: trailing blanks dropped, line breaks joined with "; ".
std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  std::string out;
  for (char c : s) {
    if (c == '\r') continue;
    if (c == '\n') out += "; ";
    else out += c;
  }
  return out;
}

class Loader {
 public:
  Loader(const std::filesystem::path& path, tinygltf::Model& model, std::string warnings)
      : file_(path.string()), model_(model), warnings_(std::move(warnings)) {}

  Scene load();

 private:
  [[noreturn]] void fail(const std::string& what) const { throw Error(file_ + ": " + what); }

  // One accessor's elements read as floats (normalized integers mapped to [0, 1] or [-1, 1])
  // or as unsigned integers, bounds checked against its buffer view and buffer.
  struct Reader {
    const uint8_t* data = nullptr;  // null: an accessor without a buffer view reads zeros
    size_t count = 0, stride = 0;
    int components = 0, componentType = 0;
    bool normalized = false;

    double component(size_t i, int c) const {
      if (!data) return 0;
      const uint8_t* p = data + i * stride + size_t(c) * size_t(tinygltf::GetComponentSizeInBytes(uint32_t(componentType)));
      auto read = [p](auto v) {
        std::memcpy(&v, p, sizeof v);
        return v;
      };
      switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return read(float{});
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? read(uint8_t{}) / 255.0 : read(uint8_t{});
        case TINYGLTF_COMPONENT_TYPE_BYTE: return normalized ? std::max(read(int8_t{}) / 127.0, -1.0) : read(int8_t{});
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return normalized ? read(uint16_t{}) / 65535.0 : read(uint16_t{});
        case TINYGLTF_COMPONENT_TYPE_SHORT: return normalized ? std::max(read(int16_t{}) / 32767.0, -1.0) : read(int16_t{});
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return read(uint32_t{});
        default: return 0;
      }
    }
  };
  Reader reader(int accessor, const std::string& where, std::initializer_list<int> types,
                std::initializer_list<int> componentTypes) const;

  std::vector<uint32_t> triangles(const tinygltf::Primitive& prim, size_t vertexCount, const std::string& where) const;
  uint32_t convertPrimitive(int mesh, int primitive);
  uint32_t mirrored(uint32_t mesh);
  void checkVersion() const;
  void convertMaterials();
  int32_t texture(const tinygltf::TextureInfo& info, bool srgb, const std::string& where);
  void visit(int node, const glm::mat4& parent, std::vector<char>& onPath);

  std::string file_;
  tinygltf::Model& model_;
  std::string warnings_;
  Scene scene_;
  std::map<std::pair<int, int>, uint32_t> primitiveMeshes_;
  std::map<uint32_t, uint32_t> mirroredMeshes_;
  std::map<std::pair<int, bool>, int32_t> textures_;  // (image, srgb) -> Scene::textures
  int32_t defaultMaterial_ = -1;
  bool haveCamera_ = false;
  float cameraFar_ = 0;  // 0: the glTF gave none (infinite projection)
};

Loader::Reader Loader::reader(int index, const std::string& where, std::initializer_list<int> types,
                              std::initializer_list<int> componentTypes) const {
  if (index < 0 || size_t(index) >= model_.accessors.size())
    fail(where + ": accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& acc = model_.accessors[size_t(index)];
  const std::string name = where + ": " + quoted(acc.name, "accessor", index);
  if (acc.sparse.isSparse) fail(name + ": sparse accessors are not supported");
  if (std::find(types.begin(), types.end(), acc.type) == types.end())
    fail(name + ": type " + std::to_string(acc.type) + " is not what this attribute takes");
  if (std::find(componentTypes.begin(), componentTypes.end(), acc.componentType) == componentTypes.end())
    fail(name + ": component type " + std::to_string(acc.componentType) + " is not what this attribute takes");
  Reader r;
  r.count = acc.count;
  r.components = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
  r.componentType = acc.componentType;
  r.normalized = acc.normalized;
  if (acc.bufferView < 0) return r;
  if (size_t(acc.bufferView) >= model_.bufferViews.size())
    fail(name + ": buffer view " + std::to_string(acc.bufferView) + " does not exist");
  const tinygltf::BufferView& view = model_.bufferViews[size_t(acc.bufferView)];
  if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size())
    fail(name + ": buffer " + std::to_string(view.buffer) + " does not exist");
  const tinygltf::Buffer& buffer = model_.buffers[size_t(view.buffer)];
  const int stride = acc.ByteStride(view);
  if (stride <= 0) fail(name + ": invalid byte stride");
  r.stride = size_t(stride);
  const size_t element = size_t(r.components) * size_t(tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType)));
  if (view.byteOffset + view.byteLength > buffer.data.size())
    fail(name + ": buffer view " + std::to_string(acc.bufferView) + " runs past the end of its buffer");
  if (acc.count > 0 && acc.byteOffset + r.stride * (acc.count - 1) + element > view.byteLength)
    fail(name + ": " + std::to_string(acc.count) + " elements run past the end of buffer view " + std::to_string(acc.bufferView));
  r.data = buffer.data.data() + view.byteOffset + acc.byteOffset;
  return r;
}

std::vector<uint32_t> Loader::triangles(const tinygltf::Primitive& prim, size_t vertexCount, const std::string& where) const {
  std::vector<uint32_t> idx;
  if (prim.indices >= 0) {
    const Reader r = reader(prim.indices, where + ": indices", {TINYGLTF_TYPE_SCALAR},
                            {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
    if (!r.data) fail(where + ": indices have no buffer view");
    idx.resize(r.count);
    for (size_t i = 0; i < r.count; ++i) {
      const double v = r.component(i, 0);
      if (v >= double(vertexCount))
        fail(where + ": index " + std::to_string(uint64_t(v)) + " at " + std::to_string(i) + " is not below the vertex count " +
             std::to_string(vertexCount));
      idx[i] = uint32_t(v);
    }
  } else {
    idx.resize(vertexCount);
    for (size_t i = 0; i < vertexCount; ++i) idx[i] = uint32_t(i);
  }
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  std::vector<uint32_t> out;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (idx.size() % 3 != 0) fail(where + ": " + std::to_string(idx.size()) + " indices are not a whole number of triangles");
    out = std::move(idx);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 0; i + 2 < idx.size(); ++i) {
      uint32_t a, b, c;
      if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        a = idx[i], b = idx[i + 1 + i % 2], c = idx[i + 2 - i % 2];
      } else {
        a = idx[i + 1], b = idx[i + 2], c = idx[0];
      }
      if (a == b || b == c || a == c) continue;  // a strip's degenerate joins
      out.insert(out.end(), {a, b, c});
    }
  } else {
    static const char* const names[] = {"points", "lines", "line loop", "line strip"};
    const std::string name = mode >= 0 && mode < 4 ? std::string(" (") + names[mode] + ")" : "";
    fail(where + ": mode " + std::to_string(mode) + name + " is not triangles");
  }
  return out;
}

uint32_t Loader::convertPrimitive(int meshIndex, int primIndex) {
  const auto key = std::make_pair(meshIndex, primIndex);
  if (auto it = primitiveMeshes_.find(key); it != primitiveMeshes_.end()) return it->second;
  const tinygltf::Mesh& gm = model_.meshes[size_t(meshIndex)];
  const tinygltf::Primitive& prim = gm.primitives[size_t(primIndex)];
  const std::string where = quoted(gm.name, "mesh", meshIndex) + " primitive " + std::to_string(primIndex);

  auto attribute = [&](const char* name) {
    auto it = prim.attributes.find(name);
    return it == prim.attributes.end() ? -1 : it->second;
  };
  const int posIndex = attribute("POSITION");
  if (posIndex < 0) fail(where + ": has no POSITION");
  const Reader pos = reader(posIndex, where + " POSITION", {TINYGLTF_TYPE_VEC3},
                            {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                             TINYGLTF_COMPONENT_TYPE_SHORT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
  const size_t n = pos.count;
  std::vector<Vertex> verts(n);
  for (size_t i = 0; i < n; ++i) {
    verts[i].position = glm::vec3(pos.component(i, 0), pos.component(i, 1), pos.component(i, 2));
    if (!std::isfinite(verts[i].position.x) || !std::isfinite(verts[i].position.y) || !std::isfinite(verts[i].position.z))
      fail(where + ": POSITION " + std::to_string(i) + " is not finite");
    verts[i].normal = glm::vec3(0);
    verts[i].uv = glm::vec2(0);
  }
  if (const int uvIndex = attribute("TEXCOORD_0"); uvIndex >= 0) {
    const Reader uv = reader(uvIndex, where + " TEXCOORD_0", {TINYGLTF_TYPE_VEC2},
                             {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
    if (uv.count != n) fail(where + ": TEXCOORD_0 has " + std::to_string(uv.count) + " elements, POSITION " + std::to_string(n));
    for (size_t i = 0; i < n; ++i) verts[i].uv = glm::vec2(uv.component(i, 0), uv.component(i, 1));
  }
  std::vector<uint32_t> idx = triangles(prim, n, where);

  const int normalIndex = attribute("NORMAL");
  if (normalIndex >= 0) {
    const Reader nr = reader(normalIndex, where + " NORMAL", {TINYGLTF_TYPE_VEC3},
                             {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT});
    if (nr.count != n) fail(where + ": NORMAL has " + std::to_string(nr.count) + " elements, POSITION " + std::to_string(n));
    for (size_t i = 0; i < n; ++i) {
      const glm::vec3 v(nr.component(i, 0), nr.component(i, 1), nr.component(i, 2));
      const float len = glm::length(v);
      if (!(len > 1e-12f) || !std::isfinite(len)) fail(where + ": NORMAL " + std::to_string(i) + " has no direction");
      verts[i].normal = v / len;
    }
  } else {
    // Flat normals, as glTF asks: each triangle its own three vertices. Triangles of no area
    // have no normal and draw nothing, so they are left out.
    std::vector<Vertex> flat;
    std::vector<uint32_t> flatIdx;
    flat.reserve(idx.size());
    for (size_t t = 0; t + 2 < idx.size(); t += 3) {
      Vertex a = verts[idx[t]], b = verts[idx[t + 1]], c = verts[idx[t + 2]];
      const glm::vec3 cr = glm::cross(b.position - a.position, c.position - a.position);
      const float len = glm::length(cr);
      if (!(len > 0) || !std::isfinite(len)) continue;
      a.normal = b.normal = c.normal = cr / len;
      for (const Vertex& v : {a, b, c}) {
        flatIdx.push_back(uint32_t(flat.size()));
        flat.push_back(v);
      }
    }
    verts = std::move(flat);
    idx = std::move(flatIdx);
  }

  Mesh mesh;
  mesh.name = gm.name.empty() ? "mesh " + std::to_string(meshIndex) : gm.name;
  if (gm.primitives.size() > 1) mesh.name += " primitive " + std::to_string(primIndex);
  mesh.vertices = std::move(verts);
  mesh.indices = std::move(idx);
  if (prim.material >= 0) {
    if (size_t(prim.material) >= model_.materials.size())
      fail(where + ": material " + std::to_string(prim.material) + " does not exist");
    mesh.material = uint32_t(prim.material);
  } else {
    if (defaultMaterial_ < 0) {
      defaultMaterial_ = int32_t(scene_.materials.size());
      Material m;
      m.name = "default";
      scene_.materials.push_back(m);
    }
    mesh.material = uint32_t(defaultMaterial_);
  }
  const uint32_t index = uint32_t(scene_.meshes.size());
  scene_.meshes.push_back(std::move(mesh));
  primitiveMeshes_[key] = index;
  return index;
}

// A mirroring transform turns counter-clockwise into clockwise; its instances get a copy of
// the mesh wound the other way, so that every instance keeps the scene's winding.
uint32_t Loader::mirrored(uint32_t mesh) {
  if (auto it = mirroredMeshes_.find(mesh); it != mirroredMeshes_.end()) return it->second;
  Mesh copy = scene_.meshes[mesh];
  copy.name += " (mirrored)";
  for (size_t t = 0; t + 2 < copy.indices.size(); t += 3) std::swap(copy.indices[t + 1], copy.indices[t + 2]);
  const uint32_t index = uint32_t(scene_.meshes.size());
  scene_.meshes.push_back(std::move(copy));
  mirroredMeshes_[mesh] = index;
  return index;
}

int32_t Loader::texture(const tinygltf::TextureInfo& info, bool srgb, const std::string& where) {
  if (info.index < 0) return -1;
  if (size_t(info.index) >= model_.textures.size()) fail(where + ": texture " + std::to_string(info.index) + " does not exist");
  if (info.texCoord != 0) fail(where + ": uses TEXCOORD_" + std::to_string(info.texCoord) + "; only TEXCOORD_0 is loaded");
  const tinygltf::Texture& tex = model_.textures[size_t(info.index)];
  const std::string texName = where + ": " + quoted(tex.name, "texture", info.index);
  if (tex.source < 0 || size_t(tex.source) >= model_.images.size()) fail(texName + ": has no image this loader can read");
  const auto key = std::make_pair(tex.source, srgb);
  if (auto it = textures_.find(key); it != textures_.end()) return it->second;

  const tinygltf::Image& img = model_.images[size_t(tex.source)];
  std::string imgName = quoted(img.name, "image", tex.source);
  if (!img.uri.empty() && img.uri.rfind("data:", 0) != 0) imgName += " (" + img.uri + ")";
  if (img.image.empty() || img.width <= 0 || img.height <= 0) {
    std::string why = trimmed(warnings_);
    fail(texName + ": " + imgName + " cannot be read" + (why.empty() ? "" : ": " + why));
  }
  if (img.bits != 8 && img.bits != 16) fail(texName + ": " + imgName + ": " + std::to_string(img.bits) + "-bit channels are not supported");
  if (img.component < 1 || img.component > 4) fail(texName + ": " + imgName + ": " + std::to_string(img.component) + " channels");
  const size_t w = size_t(img.width), h = size_t(img.height), comps = size_t(img.component), bytes = size_t(img.bits / 8);
  if (img.image.size() < w * h * comps * bytes) fail(texName + ": " + imgName + ": fewer texels than its size says");
  SceneTexture st;
  st.name = img.name.empty() ? (img.uri.empty() || img.uri.rfind("data:", 0) == 0 ? "image " + std::to_string(tex.source) : img.uri)
                             : img.name;
  st.width = uint32_t(w);
  st.height = uint32_t(h);
  st.srgb = srgb;
  st.rgba8.resize(w * h * 4);
  for (size_t p = 0; p < w * h; ++p) {
    auto channel = [&](size_t c) -> uint8_t {
      const size_t at = (p * comps + c) * bytes;
      if (bytes == 1) return img.image[at];
      uint16_t v;
      std::memcpy(&v, &img.image[at], 2);  // stb gives 16-bit texels in host order
      return uint8_t((uint32_t(v) * 255u + 32767u) / 65535u);
    };
    uint8_t* out = &st.rgba8[p * 4];
    if (comps <= 2) {
      out[0] = out[1] = out[2] = channel(0);
      out[3] = comps == 2 ? channel(1) : 255;
    } else {
      for (size_t c = 0; c < 3; ++c) out[c] = channel(c);
      out[3] = comps == 4 ? channel(3) : 255;
    }
  }
  const int32_t index = int32_t(scene_.textures.size());
  scene_.textures.push_back(std::move(st));
  textures_[key] = index;
  return index;
}

void Loader::convertMaterials() {
  for (size_t i = 0; i < model_.materials.size(); ++i) {
    const tinygltf::Material& gm = model_.materials[i];
    const std::string where = quoted(gm.name, "material", int(i));
    const auto& pbr = gm.pbrMetallicRoughness;
    Material m;
    m.name = gm.name.empty() ? "material " + std::to_string(i) : gm.name;
    if (pbr.baseColorFactor.size() != 4) fail(where + ": baseColorFactor needs 4 values");
    for (int c = 0; c < 4; ++c) {
      const double v = pbr.baseColorFactor[size_t(c)];
      if (!(v >= 0 && v <= 1)) fail(where + ": baseColorFactor[" + std::to_string(c) + "] = " + std::to_string(v) + " is outside [0, 1]");
      m.baseColor[c] = float(v);
    }
    if (!(pbr.roughnessFactor >= 0 && pbr.roughnessFactor <= 1))
      fail(where + ": roughnessFactor = " + std::to_string(pbr.roughnessFactor) + " is outside [0, 1]");
    if (!(pbr.metallicFactor >= 0 && pbr.metallicFactor <= 1))
      fail(where + ": metallicFactor = " + std::to_string(pbr.metallicFactor) + " is outside [0, 1]");
    m.roughness = float(pbr.roughnessFactor);
    m.metallic = float(pbr.metallicFactor);
    m.baseColorTexture = texture(pbr.baseColorTexture, true, where + " baseColorTexture");
    m.metallicRoughnessTexture = texture(pbr.metallicRoughnessTexture, false, where + " metallicRoughnessTexture");
    scene_.materials.push_back(std::move(m));
  }
}

void Loader::visit(int nodeIndex, const glm::mat4& parent, std::vector<char>& onPath) {
  if (nodeIndex < 0 || size_t(nodeIndex) >= model_.nodes.size()) fail("node " + std::to_string(nodeIndex) + " does not exist");
  const tinygltf::Node& node = model_.nodes[size_t(nodeIndex)];
  const std::string where = quoted(node.name, "node", nodeIndex);
  if (onPath[size_t(nodeIndex)]) fail(where + ": is its own ancestor (the node hierarchy has a cycle)");
  onPath[size_t(nodeIndex)] = 1;

  glm::mat4 local(1);
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) fail(where + ": matrix needs 16 values");
    double m[16];
    std::copy(node.matrix.begin(), node.matrix.end(), m);
    local = glm::mat4(glm::make_mat4(m));  // column-major, as glTF
  } else {
    if (!node.translation.empty()) {
      if (node.translation.size() != 3) fail(where + ": translation needs 3 values");
      local = glm::translate(local, glm::vec3(node.translation[0], node.translation[1], node.translation[2]));
    }
    if (!node.rotation.empty()) {
      if (node.rotation.size() != 4) fail(where + ": rotation needs 4 values");
      const glm::quat q(float(node.rotation[3]), float(node.rotation[0]), float(node.rotation[1]), float(node.rotation[2]));
      if (!(glm::length(q) > 1e-6f)) fail(where + ": rotation is not a rotation (zero quaternion)");
      local *= glm::mat4_cast(glm::normalize(q));
    }
    if (!node.scale.empty()) {
      if (node.scale.size() != 3) fail(where + ": scale needs 3 values");
      local = glm::scale(local, glm::vec3(node.scale[0], node.scale[1], node.scale[2]));
    }
  }
  const glm::mat4 world = parent * local;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(world[c][r])) fail(where + ": its transform is not finite");

  if (node.mesh >= 0) {
    if (size_t(node.mesh) >= model_.meshes.size()) fail(where + ": mesh " + std::to_string(node.mesh) + " does not exist");
    const float det = glm::determinant(glm::mat3(world));
    if (det == 0) fail(where + ": its transform is singular (a scale of 0)");
    for (size_t p = 0; p < model_.meshes[size_t(node.mesh)].primitives.size(); ++p) {
      uint32_t mesh = convertPrimitive(node.mesh, int(p));
      if (det < 0) mesh = mirrored(mesh);
      scene_.instances.push_back({mesh, world});
    }
  }
  if (node.camera >= 0 && !haveCamera_) {
    if (size_t(node.camera) >= model_.cameras.size()) fail(where + ": camera " + std::to_string(node.camera) + " does not exist");
    const tinygltf::Camera& cam = model_.cameras[size_t(node.camera)];
    if (cam.type == "perspective") {
      const std::string cw = quoted(cam.name, "camera", node.camera);
      const auto& p = cam.perspective;
      if (!(p.yfov > 0 && p.yfov < 3.14159)) fail(cw + ": yfov = " + std::to_string(p.yfov) + " is outside (0, pi)");
      if (!(p.znear > 0)) fail(cw + ": znear = " + std::to_string(p.znear) + " is not positive");
      if (p.zfar != 0 && !(p.zfar > p.znear)) fail(cw + ": zfar = " + std::to_string(p.zfar) + " is not beyond znear");
      haveCamera_ = true;
      scene_.camera.position = glm::vec3(world[3]);
      const glm::vec3 forward = -glm::vec3(world[2]);
      if (!(glm::length(forward) > 0)) fail(where + ": its transform is singular (a scale of 0)");
      scene_.camera.target = scene_.camera.position + glm::normalize(forward);
      scene_.camera.fovYDegrees = float(glm::degrees(p.yfov));
      scene_.camera.nearPlane = float(p.znear);
      cameraFar_ = float(p.zfar);
    }
  }
  for (int child : node.children) visit(child, world, onPath);
  onPath[size_t(nodeIndex)] = 0;
}

// glTF 2.0 spec, 3.2 "Asset": `version` ("<major>.<minor>") is required; a loader refuses a major
// version it does not implement and any `minVersion` above the version it implements. A newer
// minor version without a minVersion is meant to load (minor versions stay backwards compatible).
// This loader implements 2.0.
void Loader::checkVersion() const {
  const auto parse = [this](const std::string& text, const char* key) {
    const size_t dot = text.find('.');
    const auto digits = [](const std::string& s) {
      return !s.empty() && s.size() < 9 && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
    };
    if (dot == std::string::npos || !digits(text.substr(0, dot)) || !digits(text.substr(dot + 1)))
      fail(std::string(key) + " \"" + text + "\" is not <major>.<minor>");
    return std::pair<int, int>(std::stoi(text.substr(0, dot)), std::stoi(text.substr(dot + 1)));
  };
  const tinygltf::Asset& asset = model_.asset;
  const auto [major, minor] = parse(asset.version, "asset.version");
  if (major != 2) fail("asset.version \"" + asset.version + "\": glTF " + std::to_string(major) + " is not supported (this loader reads glTF 2.x)");
  if (!asset.minVersion.empty()) {
    const auto min = parse(asset.minVersion, "asset.minVersion");
    if (min > std::pair<int, int>(major, minor))
      fail("asset.minVersion \"" + asset.minVersion + "\" is above asset.version \"" + asset.version + "\"");
    if (min > std::pair<int, int>(2, 0))
      fail("asset.minVersion \"" + asset.minVersion + "\": this loader implements glTF 2.0 only");
  }
}

Scene Loader::load() {
  checkVersion();
  convertMaterials();
  std::vector<int> roots;
  if (!model_.scenes.empty()) {
    const int s = model_.defaultScene >= 0 ? model_.defaultScene : 0;
    if (size_t(s) >= model_.scenes.size()) fail("scene " + std::to_string(s) + " does not exist");
    roots = model_.scenes[size_t(s)].nodes;
  } else {
    std::vector<char> isChild(model_.nodes.size(), 0);
    for (const auto& n : model_.nodes)
      for (int c : n.children)
        if (c >= 0 && size_t(c) < isChild.size()) isChild[size_t(c)] = 1;
    for (size_t i = 0; i < model_.nodes.size(); ++i)
      if (!isChild[i]) roots.push_back(int(i));
  }
  std::vector<char> onPath(model_.nodes.size(), 0);
  for (int r : roots) visit(r, glm::mat4(1), onPath);
  if (scene_.instances.empty()) fail("has no meshes to draw in its scene");

  computeBounds(scene_);
  if (haveCamera_) {
    if (cameraFar_ == 0) {
      const float diagonal = glm::length(scene_.boundsMax - scene_.boundsMin);
      cameraFar_ = std::max(4 * diagonal, 2 * scene_.camera.nearPlane);
    }
    scene_.camera.farPlane = cameraFar_;
  } else {
    scene_.camera = cameraForBounds(scene_.boundsMin, scene_.boundsMax);
  }
  return std::move(scene_);
}

}  // namespace

Scene loadGltf(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(file + ": no such file");
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  tinygltf::TinyGLTF gltf;
  tinygltf::Model model;
  std::string err, warn;
  bool ok;
  if (ext == ".glb") ok = gltf.LoadBinaryFromFile(&model, &err, &warn, file);
  else if (ext == ".gltf") ok = gltf.LoadASCIIFromFile(&model, &err, &warn, file);
  else throw Error(file + ": not a glTF file (.gltf or .glb)");
  if (!ok) {
    const std::string why = trimmed(err.empty() ? warn : err);
    throw Error(file + ": cannot parse glTF" + (why.empty() ? "" : ": " + why));
  }
  Scene scene = Loader(path, model, warn).load();
  scene.name = path.stem().string();
  scene.source = file;
  return scene;
}

}  // namespace squall::techniques::detail
