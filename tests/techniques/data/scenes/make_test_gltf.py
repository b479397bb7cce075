#!/usr/bin/env python3
"""Writes the hand-made glTF test files next to this script (run once; the outputs are committed).

hierarchy.gltf / hierarchy.glb: a root node (translate 10 x, rotate 90 degrees about y) over a
child given as a matrix (scale 2, translate -5 z) holding a textured unit quad, a mirrored child
(scale -1 x) holding a triangle without normals, texture coordinates or material, and a camera
node. checker.png is the quad's 2x2 base colour texture (red, green / blue, white); its
metallic-roughness texture is a 1x1 PNG embedded as a data URI.
"""
import base64, json, struct, zlib, pathlib

here = pathlib.Path(__file__).resolve().parent

def png(width, height, rgba_rows):
    raw = b"".join(b"\x00" + bytes(row) for row in rgba_rows)
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))

(here / "checker.png").write_bytes(png(2, 2, [[255, 0, 0, 255, 0, 255, 0, 255], [0, 0, 255, 255, 255, 255, 255, 255]]))
mr_png = png(1, 1, [[0, 128, 255, 255]])

quad_pos = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
quad_nrm = struct.pack("<12f", *([0, 0, 1] * 4))
quad_uv = struct.pack("<8f", 0, 1, 1, 1, 1, 0, 0, 0)
quad_idx = struct.pack("<6H", 0, 1, 2, 0, 2, 3)
tri_pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 0, -1)
blob = quad_pos + quad_nrm + quad_uv + quad_idx + tri_pos
views, offset = [], 0
for part in (quad_pos, quad_nrm, quad_uv, quad_idx, tri_pos):
    views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(part)})
    offset += len(part)

doc = {
    "asset": {"version": "2.0", "generator": "squall make_test_gltf.py"},
    "scene": 0,
    "scenes": [{"nodes": [0, 2]}],
    "nodes": [
        {"name": "root", "translation": [10, 0, 0], "rotation": [0, 0.7071067811865476, 0, 0.7071067811865476], "children": [1, 3]},
        {"name": "child", "matrix": [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, -5, 1], "mesh": 0},
        {"name": "eye", "translation": [0, 2, 10], "camera": 0},
        {"name": "mirror", "scale": [-1, 1, 1], "mesh": 1},
    ],
    "cameras": [{"name": "view", "type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.05, "zfar": 500}}],
    "meshes": [
        {"name": "quad", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0, "mode": 4}]},
        {"name": "tri", "primitives": [{"attributes": {"POSITION": 4}}]},
    ],
    "materials": [{
        "name": "painted",
        "pbrMetallicRoughness": {
            "baseColorFactor": [0.5, 0.25, 1.0, 1.0], "roughnessFactor": 0.4, "metallicFactor": 0.1,
            "baseColorTexture": {"index": 0}, "metallicRoughnessTexture": {"index": 1}},
    }],
    "textures": [{"source": 0}, {"source": 1}],
    "images": [{"name": "checker", "uri": "checker.png"},
               {"name": "mr", "uri": "data:image/png;base64," + base64.b64encode(mr_png).decode()}],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
        {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
        {"bufferView": 4, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, -1], "max": [1, 0, 0]},
    ],
    "bufferViews": views,
    "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
}
(here / "hierarchy.gltf").write_text(json.dumps(doc, indent=1) + "\n")

# The same scene as a binary glTF: the buffer in the BIN chunk.
doc["buffers"] = [{"byteLength": len(blob)}]
js = json.dumps(doc).encode()
js += b" " * (-len(js) % 4)
bin_ = blob + b"\x00" * (-len(blob) % 4)
glb = (struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(js) + 8 + len(bin_))
       + struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_), 0x004E4942) + bin_)
(here / "hierarchy.glb").write_bytes(glb)
