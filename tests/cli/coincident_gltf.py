"""coincident_gltf.py OUT N: a flat glTF scene (a floor of two triangles at y = 0, so the scene
box has no thickness) followed by N exact copies of the floor's first triangle, in every vertex
order: the reproduction of "20,000 identical triangles" (issue #19, item 12)."""
import base64
import json
import struct
import sys

out, copies = sys.argv[1], int(sys.argv[2])
positions = [(-1.0, 0.0, -1.0), (1.0, 0.0, -1.0), (1.0, 0.0, 1.0), (-1.0, 0.0, 1.0)]
orders = [(0, 1, 2), (1, 2, 0), (2, 0, 1), (0, 2, 1), (2, 1, 0), (1, 0, 2)]
indices = [0, 1, 2, 0, 2, 3] + [v for i in range(copies) for v in orders[i % 6]]
vertex_bytes = b"".join(struct.pack("<3f", *p) for p in positions)
index_bytes = struct.pack(f"<{len(indices)}I", *indices)
data = vertex_bytes + index_bytes
gltf = {
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "buffers": [{"byteLength": len(data),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(vertex_bytes)},
                    {"buffer": 0, "byteOffset": len(vertex_bytes), "byteLength": len(index_bytes)}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3",
                   "min": [-1.0, 0.0, -1.0], "max": [1.0, 0.0, 1.0]},
                  {"bufferView": 1, "componentType": 5125, "count": len(indices), "type": "SCALAR"}],
}
with open(out, "w", encoding="utf-8") as f:
    json.dump(gltf, f)
