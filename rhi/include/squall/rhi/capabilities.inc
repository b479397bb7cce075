// squall rhi — the one list of device capabilities (X-macro, like commands.inc).
//
//   SQUALL_CAPABILITY(name, label)
//
// Expanded into rhi::Capabilities' bool fields and rhi::kCapabilityFields (types.h), which
// `squall devices` prints and tier files name in their "needs" (techniques/tiers). Each
// backend reports every one honestly; a new one is added here and in each backend's report.
// SQUALL_CAPABILITY is undefined at the end of this file.

SQUALL_CAPABILITY(compute, "compute")
SQUALL_CAPABILITY(geometryShader, "geometry shaders")
SQUALL_CAPABILITY(drawIndirect, "indirect draws")
SQUALL_CAPABILITY(multiDrawIndirect, "multi-draw indirect")  // drawCount > 1 in one indirect draw
SQUALL_CAPABILITY(drawIndirectFirstInstance, "indirect first instance")
// Indexed indirect draws with the index buffer bound at a non-zero offset (GL has none).
SQUALL_CAPABILITY(indirectIndexOffset, "indirect index offset")
SQUALL_CAPABILITY(storageBuffers, "storage buffers")  // in compute; vertex/fragment: the next two
SQUALL_CAPABILITY(vertexStores, "vertex stores")      // storage writes from vertex/geometry shaders
SQUALL_CAPABILITY(fragmentStores, "fragment stores")  // storage writes from fragment shaders
SQUALL_CAPABILITY(timestamps, "timestamps")
SQUALL_CAPABILITY(textureLayerRanges, "texture layer ranges")  // sampling a sub-range of an array's layers
SQUALL_CAPABILITY(linesAndPoints, "lines and points")  // rasterizing lines and points (triangles: always)

#undef SQUALL_CAPABILITY
