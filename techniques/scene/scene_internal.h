// What the scene sources (built-in town, glTF, scene file) share; not part of the public API.
#pragma once

#include <squall/techniques/scene.h>

#include <filesystem>

namespace squall::techniques::detail {

// Each mesh's object-space bounds, then the scene's world bounds over all instances.
void computeBounds(Scene& scene);

// A camera south of and above the centre of [lo, hi], looking at it, that sees the bounding
// sphere whole at a 60 degree vertical field of view.
Camera cameraForBounds(glm::vec3 lo, glm::vec3 hi);

// A glTF 2.0 file (.gltf or .glb); see loadScene in scene.h.
Scene loadGltf(const std::filesystem::path& path);

}  // namespace squall::techniques::detail
