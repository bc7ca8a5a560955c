"""Writes materials.gltf and stripes.png: a glTF 2.0 file made for
glaze's material import, one quad per material, each glTF material
feature glaze reads:

- "textured" (x = -5): baseColorTexture embedded in a buffer view (a 4×4
  checker, nearest, repeat) under KHR_texture_transform (scale 2, offset
  0.25 in u), metallic 0, roughness 0.5, emissiveFactor with
  KHR_materials_emissive_strength 2, and an optional extension glaze does
  not read (KHR_materials_clearcoat: a warning);
- "mask" (x = -2.5): baseColorTexture as a data URI, alpha rising from 0
  to 1 across u, alphaMode MASK with alphaCutoff 0.4, nearest, clamp; a
  quad with no material (glTF's default) behind it shows through the
  cut half;
- "blend" (x = 0): baseColorFactor alpha 0.5, alphaMode BLEND;
- "double-sided" (x = 2.5): a quad facing away from the camera (-z),
  doubleSided, so its back face shows, lit with its normal reversed;
- "stripes" (x = 5): baseColorTexture from the file beside it
  (stripes.png), metallicRoughnessTexture from the same image.

The camera of materials.toml looks down -z from +z. Run:
python3 make_materials.py (deterministic; the files are committed).
"""
import base64, json, struct, zlib

def png(w, h, rows):
    """An RGBA8 PNG from rows of (r, g, b, a) tuples."""
    raw = b"".join(b"\x00" + b"".join(bytes(px) for px in row) for row in rows)
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))

checker = png(4, 4, [[(230, 200, 40, 255) if (x + y) % 2 else (30, 60, 160, 255) for x in range(4)] for y in range(4)])
ramp = png(8, 1, [[(255, 255, 255, round(255 * x / 7)) for x in range(8)]])
# R stripes in u; G (roughness) and B (metallic) vary in v.
stripes = png(8, 8, [[(240 if x % 2 else 40, 60 + 24 * y, 0 if y < 4 else 255, 255) for x in range(8)] for y in range(8)])
open("stripes.png", "wb").write(stripes)

buf = bytearray()
views, accessors = [], []

def align():
    while len(buf) % 4:
        buf.append(0)

def view(data):
    align()
    views.append({"buffer": 0, "byteOffset": len(buf), "byteLength": len(data)})
    buf.extend(data)
    return len(views) - 1

def accessor(data, ctype, count, typ, mn=None, mx=None):
    a = {"bufferView": view(data), "componentType": ctype, "count": count, "type": typ}
    if mn is not None:
        a["min"] = mn; a["max"] = mx
    accessors.append(a)
    return len(accessors) - 1

F, U16 = 5126, 5123
uvs = [(0, 1), (1, 1), (1, 0), (0, 0)]
uv = accessor(b"".join(struct.pack("<2f", *t) for t in uvs), F, 4, "VEC2")
ix = accessor(struct.pack("<6H", 0, 1, 2, 0, 2, 3), U16, 6, "SCALAR")

def quad(x, z=0.0, facing=1):
    """A unit quad at (x, 0, z) facing +z (or -z: its corners mirrored
    in x so it winds counter-clockwise seen from -z)."""
    c = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    ps = [(x + facing * a, b, z) for a, b in c]
    pos = accessor(b"".join(struct.pack("<3f", *p) for p in ps), F, 4, "VEC3",
                   mn=[min(p[0] for p in ps), -1, z], mx=[max(p[0] for p in ps), 1, z])
    nor = accessor(struct.pack("<12f", *([0, 0, facing] * 4)), F, 4, "VEC3")
    return {"POSITION": pos, "NORMAL": nor, "TEXCOORD_0": uv}

checker_view = view(checker)
align()
doc = {
    "asset": {"version": "2.0", "generator": "glaze tests/scenes/models/make_materials.py"},
    "extensionsUsed": ["KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_materials_clearcoat"],
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"name": "quads", "mesh": 0}],
    "meshes": [{"primitives": [
        {"attributes": quad(-5), "indices": ix, "material": 0},
        {"attributes": quad(-2.5), "indices": ix, "material": 1},
        {"attributes": quad(-2.5, z=-0.5), "indices": ix},
        {"attributes": quad(0), "indices": ix, "material": 2},
        {"attributes": quad(2.5, facing=-1), "indices": ix, "material": 3},
        {"attributes": quad(5), "indices": ix, "material": 4},
    ]}],
    "materials": [
        {"name": "textured",
         "pbrMetallicRoughness": {
             "baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {"scale": [2, 2], "offset": [0.25, 0]}}},
             "metallicFactor": 0.0, "roughnessFactor": 0.5},
         "emissiveFactor": [0.1, 0.05, 0.0],
         "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2.0},
                        "KHR_materials_clearcoat": {"clearcoatFactor": 1.0}}},
        {"name": "mask",
         "pbrMetallicRoughness": {"baseColorTexture": {"index": 1}, "metallicFactor": 0.0},
         "alphaMode": "MASK", "alphaCutoff": 0.4},
        {"name": "blend",
         "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.9, 0.5], "metallicFactor": 0.0, "roughnessFactor": 0.3},
         "alphaMode": "BLEND"},
        {"name": "double-sided",
         "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.2, 0.1, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6},
         "doubleSided": True},
        {"name": "stripes",
         "pbrMetallicRoughness": {"baseColorTexture": {"index": 2}, "metallicRoughnessTexture": {"index": 3}}},
    ],
    "textures": [
        {"source": 0, "sampler": 0},
        {"source": 1, "sampler": 1},
        {"source": 2, "sampler": 0},
        {"source": 2, "sampler": 0},
    ],
    "samplers": [
        {"magFilter": 9728, "minFilter": 9728, "wrapS": 10497, "wrapT": 10497},
        {"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071},
    ],
    "images": [
        {"bufferView": checker_view, "mimeType": "image/png"},
        {"uri": "data:image/png;base64," + base64.b64encode(ramp).decode()},
        {"uri": "stripes.png"},
    ],
    "accessors": accessors,
    "bufferViews": views,
    "buffers": [{"byteLength": len(buf),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(buf)).decode()}],
}
open("materials.gltf", "w").write(json.dumps(doc, indent=1) + "\n")
