// The frame's own parts, private to techniques/frame/.
#pragma once

#include <squall/techniques/technique.h>

namespace squall::techniques {

// Uploads meshes, textures (with box-filtered mips), materials and instances. Throws
// squall::Error naming the scene and the index for a reference to what does not exist.
SceneOnDevice uploadScene(rhi::Device& device, const Scene& scene);

}  // namespace squall::techniques
