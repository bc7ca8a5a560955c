"""Writes quads.gltf: a glTF 2.0 file made for glaze's tests, every
accessor form glaze reads, three quads under a node hierarchy:

- node "left" (TRS: translation, a quaternion turn about z): mesh 0,
  POSITION and NORMAL interleaved in one strided view, float TEXCOORD_0,
  u16 indices, no TANGENT (glaze generates MikkTSpace tangents);
- node "middle" (a matrix): mesh 1, separate views, TEXCOORD_0 as
  normalized u16, TANGENT given, u8 indices;
- node "right" (a mirror: scale -1 in x, under a parent that moves it):
  mesh 2, no NORMAL (flat normals generated), no indices, POSITION with a
  sparse accessor that moves one vertex.

Run: python3 make_quads.py (deterministic; the file is committed).
"""
import base64, json, struct

buf = bytearray()
views, accessors = [], []

def align():
    while len(buf) % 4:
        buf.append(0)

def view(data, stride=None, target=None):
    align()
    v = {"buffer": 0, "byteOffset": len(buf), "byteLength": len(data)}
    if stride: v["byteStride"] = stride
    if target: v["target"] = target
    buf.extend(data)
    views.append(v)
    return len(views) - 1

def accessor(view_i, ctype, count, typ, offset=0, normalized=False, mn=None, mx=None, sparse=None):
    a = {"bufferView": view_i, "byteOffset": offset, "componentType": ctype, "count": count, "type": typ}
    if view_i is None: del a["bufferView"]; del a["byteOffset"]
    if normalized: a["normalized"] = True
    if mn is not None: a["min"] = mn; a["max"] = mx
    if sparse: a["sparse"] = sparse
    accessors.append(a)
    return len(accessors) - 1

F, U8, U16 = 5126, 5121, 5123
quad = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
uvs = [(0, 1), (1, 1), (1, 0), (0, 0)]
# mesh 0: interleaved position+normal (stride 24)
inter = b"".join(struct.pack("<6f", *p, 0, 0, 1) for p in quad)
v0 = view(inter, stride=24, target=34962)
pos0 = accessor(v0, F, 4, "VEC3", 0, mn=[-1, -1, 0], mx=[1, 1, 0])
nor0 = accessor(v0, F, 4, "VEC3", 12)
uv0 = accessor(view(b"".join(struct.pack("<2f", *t) for t in uvs)), F, 4, "VEC2")
ix0 = accessor(view(struct.pack("<6H", 0, 1, 2, 0, 2, 3)), U16, 6, "SCALAR")
# mesh 1: normalized u16 uvs, tangents given, u8 indices
pos1 = accessor(view(b"".join(struct.pack("<3f", *p) for p in quad)), F, 4, "VEC3", mn=[-1, -1, 0], mx=[1, 1, 0])
nor1 = accessor(view(struct.pack("<12f", *([0, 0, 1] * 4))), F, 4, "VEC3")
uv1 = accessor(view(b"".join(struct.pack("<2H", int(u * 65535), int(v * 65535)) for u, v in uvs)), U16, 4, "VEC2", normalized=True)
tan1 = accessor(view(struct.pack("<16f", *([1, 0, 0, 1] * 4))), F, 4, "VEC4")
ix1 = accessor(view(bytes([0, 1, 2, 0, 2, 3])), U8, 6, "SCALAR")
# mesh 2: unindexed, no normals; a sparse accessor lowers a corner
tri = [quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]]
tuv = [uvs[0], uvs[1], uvs[2], uvs[0], uvs[2], uvs[3]]
pos2_base = view(b"".join(struct.pack("<3f", *p) for p in tri))
sp_ix = view(struct.pack("<H", 1))
sp_val = view(struct.pack("<3f", 1.0, -1.2, 0.0))
pos2 = accessor(pos2_base, F, 6, "VEC3", mn=[-1, -1.2, 0], mx=[1, 1, 0],
                sparse={"count": 1, "indices": {"bufferView": sp_ix, "componentType": U16},
                        "values": {"bufferView": sp_val}})
uv2 = accessor(view(b"".join(struct.pack("<2f", *t) for t in tuv)), F, 6, "VEC2")
align()

doc = {
    "asset": {"version": "2.0", "generator": "glaze tests/scenes/models/make_quads.py"},
    "scene": 0,
    "scenes": [{"nodes": [0, 1, 2]}],
    "nodes": [
        {"name": "left", "mesh": 0, "translation": [-2.4, 0, 0],
         "rotation": [0, 0, 0.17364817766693033, 0.984807753012208]},
        {"name": "middle", "mesh": 1,
         "matrix": [0.9, 0, 0, 0, 0, 0.9, 0, 0, 0, 0, 0.9, 0, 0, 0.1, 0, 1]},
        {"name": "right-parent", "translation": [2.4, 0, 0], "children": [3]},
        {"name": "right", "mesh": 2, "scale": [-1, 1, 1]},
    ],
    "meshes": [
        {"primitives": [{"attributes": {"POSITION": pos0, "NORMAL": nor0, "TEXCOORD_0": uv0}, "indices": ix0}]},
        {"primitives": [{"attributes": {"POSITION": pos1, "NORMAL": nor1, "TEXCOORD_0": uv1, "TANGENT": tan1}, "indices": ix1}]},
        {"primitives": [{"attributes": {"POSITION": pos2, "TEXCOORD_0": uv2}}]},
    ],
    "accessors": accessors,
    "bufferViews": views,
    "buffers": [{"byteLength": len(buf),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(buf)).decode()}],
}
open("quads.gltf", "w").write(json.dumps(doc, indent=1) + "\n")
