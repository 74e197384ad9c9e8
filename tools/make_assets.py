#!/usr/bin/env python3
"""Generate comb's committed test assets, deterministically.

Makes:
  assets/sphere.glb   glTF 2.0 binary: one mesh, one triangle-list primitive,
                      a UV sphere of radius 1 centred at the origin, Y up,
                      48 longitude segments x 32 latitude rings, with
                      POSITION / NORMAL / TEXCOORD_0 and UNSIGNED_INT indices.
  assets/hairmap.png  256x128 8-bit RGBA hair map: RGB (128,128,128), alpha =
                      hair length / density (see hair_alpha() for the pattern).

Run from the repository root:
    python3 tools/make_assets.py            # writes into assets/
    python3 tools/make_assets.py --check    # writes, then re-reads and verifies

Only the Python standard library is used. The output is byte-identical on
every run (for the same zlib build); files are written atomically (temporary
file in the same directory, then os.replace).

Sphere layout (three.js-style convention):
  theta = pi * i / RINGS          (0 at the north pole +Y, pi at the south pole)
  phi   = 2 pi * u
  x = -cos(phi) sin(theta),  y = cos(theta),  z = sin(phi) sin(theta)
  so u = 0 / 1 is the seam at -X, u = 0.25 faces +Z (the glTF front),
  u = 0.5 is +X, and u increases to the right when seen from outside.
  TEXCOORD_0 = (u, v) with v = theta / pi (glTF origin top-left).
  Rows i = 1..RINGS-1 have SEGMENTS+1 vertices (seam duplicated, u = j/SEGMENTS).
  Each pole has SEGMENTS vertices, one per pole triangle, at
  u = (j + 0.5) / SEGMENTS, so the pole rows are single triangles (no
  zero-area quads). Front faces are counter-clockwise seen from outside.
"""

import argparse
import hashlib
import json
import math
import os
import struct
import sys
import zlib

SEGMENTS = 48  # longitude
RINGS = 32  # latitude

PNG_W = 256
PNG_H = 128
GREY = 128

# Hair map pattern parameters (tests rely on these; keep in sync with the docs).
SOUTH_FADE_START = 0.70  # alpha starts fading here (in v) ...
SOUTH_FADE_END = 0.85  # ... and is exactly 0 for v >= this
BALD_U = 0.25  # bald oval centre
BALD_V = 0.45
BALD_RU = 0.06  # bald oval semi-axes in UV units
BALD_RV = 0.10
BALD_RAMP = 1.5  # alpha ramps from 0 at r = 1 back to full at r = BALD_RAMP

GLB_MAGIC = 0x46546C67  # "glTF"
CHUNK_JSON = 0x4E4F534A  # "JSON"
CHUNK_BIN = 0x004E4942  # "BIN\0"

FLOAT = 5126
UNSIGNED_INT = 5125
ARRAY_BUFFER = 34962
ELEMENT_ARRAY_BUFFER = 34963
TRIANGLES = 4

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ASSETS_DIR = os.path.join(REPO_ROOT, "assets")
GLB_PATH = os.path.join(ASSETS_DIR, "sphere.glb")
PNG_PATH = os.path.join(ASSETS_DIR, "hairmap.png")


def f32(x):
    """Round a Python float to float32 (and turn -0.0 into 0.0)."""
    return struct.unpack("<f", struct.pack("<f", x + 0.0))[0] + 0.0


def write_atomic(path, data):
    d = os.path.dirname(path)
    os.makedirs(d, exist_ok=True)
    tmp = os.path.join(d, ".%s.tmp.%d" % (os.path.basename(path), os.getpid()))
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


# --------------------------------------------------------------------------
# Sphere
# --------------------------------------------------------------------------


def sphere_vertex(theta, phi):
    st = math.sin(theta)
    return (-math.cos(phi) * st, math.cos(theta), math.sin(phi) * st)


def build_sphere():
    """Return (positions, normals, uvs, indices); floats already float32-exact."""
    positions, uvs = [], []

    def add(theta, u, v):
        p = sphere_vertex(theta, 2.0 * math.pi * u)
        positions.append(tuple(f32(c) for c in p))
        uvs.append((f32(u), f32(v)))
        return len(positions) - 1

    # North pole: one vertex per segment.
    north = [add(0.0, (j + 0.5) / SEGMENTS, 0.0) for j in range(SEGMENTS)]
    # Interior rows, seam duplicated.
    rows = []
    for i in range(1, RINGS):
        theta = math.pi * i / RINGS
        v = i / RINGS
        rows.append([add(theta, j / SEGMENTS, v) for j in range(SEGMENTS + 1)])
    # South pole.
    south = [add(math.pi, (j + 0.5) / SEGMENTS, 1.0) for j in range(SEGMENTS)]

    # Exact pole / exact coordinates where sin/cos are not exact.
    def snap(p):
        return tuple(
            f32(0.0) if abs(c) < 1e-15 else c for c in p
        )

    positions = [snap(p) for p in positions]

    # Normals: positions are on the unit sphere; renormalise in double, store f32.
    normals = []
    for p in positions:
        n = math.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
        normals.append(tuple(f32(c / n) for c in p))

    indices = []
    # Pole row (north): pole_j, (1, j), (1, j+1)  -- CCW from outside.
    first = rows[0]
    for j in range(SEGMENTS):
        indices += [north[j], first[j], first[j + 1]]
    # Quads between interior rows: a=(i,j) b=(i+1,j) c=(i+1,j+1) d=(i,j+1).
    for r in range(len(rows) - 1):
        top, bot = rows[r], rows[r + 1]
        for j in range(SEGMENTS):
            a, b, c, d = top[j], bot[j], bot[j + 1], top[j + 1]
            indices += [a, b, c, a, c, d]
    # Pole row (south): (last, j), pole_j, (last, j+1).
    last = rows[-1]
    for j in range(SEGMENTS):
        indices += [last[j], south[j], last[j + 1]]
    return positions, normals, uvs, indices


def pack_floats(tuples):
    flat = [c for t in tuples for c in t]
    return struct.pack("<%df" % len(flat), *flat)


def pad4(data, fill):
    return data + fill * ((-len(data)) % 4)


def build_glb():
    positions, normals, uvs, indices = build_sphere()
    blobs = [
        (pack_floats(positions), ARRAY_BUFFER),
        (pack_floats(normals), ARRAY_BUFFER),
        (pack_floats(uvs), ARRAY_BUFFER),
        (struct.pack("<%dI" % len(indices), *indices), ELEMENT_ARRAY_BUFFER),
    ]
    bin_data = b""
    views = []
    for blob, target in blobs:
        bin_data = pad4(bin_data, b"\x00")
        views.append(
            {
                "buffer": 0,
                "byteOffset": len(bin_data),
                "byteLength": len(blob),
                "target": target,
            }
        )
        bin_data += blob
    bin_data = pad4(bin_data, b"\x00")

    pmin = [min(p[k] for p in positions) for k in range(3)]
    pmax = [max(p[k] for p in positions) for k in range(3)]
    nv = len(positions)
    gltf = {
        "asset": {"version": "2.0", "generator": "comb tools/make_assets.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "sphere", "mesh": 0}],
        "meshes": [
            {
                "name": "sphere",
                "primitives": [
                    {
                        "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                        "indices": 3,
                        "mode": TRIANGLES,
                    }
                ],
            }
        ],
        "accessors": [
            {
                "bufferView": 0,
                "byteOffset": 0,
                "componentType": FLOAT,
                "count": nv,
                "type": "VEC3",
                "min": pmin,
                "max": pmax,
            },
            {
                "bufferView": 1,
                "byteOffset": 0,
                "componentType": FLOAT,
                "count": nv,
                "type": "VEC3",
            },
            {
                "bufferView": 2,
                "byteOffset": 0,
                "componentType": FLOAT,
                "count": nv,
                "type": "VEC2",
            },
            {
                "bufferView": 3,
                "byteOffset": 0,
                "componentType": UNSIGNED_INT,
                "count": len(indices),
                "type": "SCALAR",
            },
        ],
        "bufferViews": views,
        "buffers": [{"byteLength": len(bin_data)}],
    }
    json_bytes = json.dumps(gltf, separators=(",", ":"), sort_keys=True).encode("utf-8")
    json_bytes = pad4(json_bytes, b" ")
    total = 12 + 8 + len(json_bytes) + 8 + len(bin_data)
    out = struct.pack("<III", GLB_MAGIC, 2, total)
    out += struct.pack("<II", len(json_bytes), CHUNK_JSON) + json_bytes
    out += struct.pack("<II", len(bin_data), CHUNK_BIN) + bin_data
    return out, nv, len(indices) // 3


# --------------------------------------------------------------------------
# Hair map
# --------------------------------------------------------------------------


def smoothstep(e0, e1, x):
    t = min(1.0, max(0.0, (x - e0) / (e1 - e0)))
    return t * t * (3.0 - 2.0 * t)


def hair_length(u, v):
    """Relative hair length in [0.6, 1.0]: low-frequency sum of sines.

    u-dependent terms use integer frequencies (seamless at u = 0/1) and are
    weighted by sin(pi v) so they vanish at the poles (no pinch point).
    """
    pole = math.sin(math.pi * v)
    s = (
        0.40 * pole * math.sin(2.0 * math.pi * 2.0 * u + 0.5)
        + 0.35 * math.sin(2.0 * math.pi * 1.5 * v + 1.1)
        + 0.25 * pole * math.sin(2.0 * math.pi * (u + v) + 2.0)
    )  # |s| <= 1
    return 0.8 + 0.2 * s


def bald_r(u, v):
    return math.hypot((u - BALD_U) / BALD_RU, (v - BALD_V) / BALD_RV)


def hair_alpha(u, v):
    """Alpha in [0, 255] for UV (u, v): length * south fade * bald oval."""
    south = 1.0 - smoothstep(SOUTH_FADE_START, SOUTH_FADE_END, v)
    bald = smoothstep(1.0, BALD_RAMP, bald_r(u, v))
    a = int(math.floor(255.0 * hair_length(u, v) * south * bald + 0.5))
    return max(0, min(255, a))


def png_chunk(kind, payload):
    return (
        struct.pack(">I", len(payload))
        + kind
        + payload
        + struct.pack(">I", zlib.crc32(kind + payload) & 0xFFFFFFFF)
    )


def build_png():
    raw = bytearray()
    alphas = []
    for y in range(PNG_H):
        v = (y + 0.5) / PNG_H
        raw.append(0)  # filter type 0 (None)
        for x in range(PNG_W):
            u = (x + 0.5) / PNG_W
            a = hair_alpha(u, v)
            alphas.append(a)
            raw += bytes((GREY, GREY, GREY, a))
    raw = bytes(raw)
    ihdr = struct.pack(">IIBBBBB", PNG_W, PNG_H, 8, 6, 0, 0, 0)
    png = (
        b"\x89PNG\r\n\x1a\n"
        + png_chunk(b"IHDR", ihdr)
        + png_chunk(b"IDAT", zlib.compress(raw, 9))
        + png_chunk(b"IEND", b"")
    )
    return png, raw, alphas


# --------------------------------------------------------------------------
# Checks
# --------------------------------------------------------------------------


class CheckError(Exception):
    pass


def expect(cond, msg):
    if not cond:
        raise CheckError(msg)


COMPONENT_SIZE = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
TYPE_COUNT = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
COMPONENT_FMT = {5123: "H", 5125: "I", 5126: "f"}


def read_accessor(gltf, bin_data, idx):
    acc = gltf["accessors"][idx]
    view = gltf["bufferViews"][acc["bufferView"]]
    csize = COMPONENT_SIZE[acc["componentType"]]
    ncomp = TYPE_COUNT[acc["type"]]
    elem = csize * ncomp
    stride = view.get("byteStride", elem)
    expect(stride == elem, "accessor %d: unexpected stride" % idx)
    off = acc.get("byteOffset", 0)
    expect(off % csize == 0, "accessor %d: misaligned offset" % idx)
    expect(view["byteOffset"] % 4 == 0, "bufferView not 4-byte aligned")
    expect(
        off + acc["count"] * elem <= view["byteLength"],
        "accessor %d overruns its bufferView" % idx,
    )
    expect(
        view["byteOffset"] + view["byteLength"] <= len(bin_data),
        "bufferView overruns BIN chunk",
    )
    expect(
        off + acc["count"] * elem == view["byteLength"],
        "accessor %d does not fill its bufferView exactly" % idx,
    )
    start = view["byteOffset"] + off
    n = acc["count"] * ncomp
    vals = struct.unpack_from("<%d%s" % (n, COMPONENT_FMT[acc["componentType"]]), bin_data, start)
    if ncomp == 1:
        return list(vals), acc
    return [tuple(vals[k : k + ncomp]) for k in range(0, n, ncomp)], acc


def check_glb(path):
    with open(path, "rb") as fh:
        data = fh.read()
    expect(len(data) >= 12, "glb too short")
    magic, version, length = struct.unpack_from("<III", data, 0)
    expect(magic == GLB_MAGIC, "bad magic")
    expect(version == 2, "bad version")
    expect(length == len(data), "header length %d != file size %d" % (length, len(data)))
    expect(length % 4 == 0, "file length not a multiple of 4")
    jlen, jtype = struct.unpack_from("<II", data, 12)
    expect(jtype == CHUNK_JSON, "first chunk is not JSON")
    expect(jlen % 4 == 0, "JSON chunk not padded")
    jbytes = data[20 : 20 + jlen]
    gltf = json.loads(jbytes.decode("utf-8"))
    tail = jbytes[jbytes.rindex(b"}") + 1 :]
    expect(tail == b" " * len(tail), "JSON chunk not padded with spaces")
    boff = 20 + jlen
    blen, btype = struct.unpack_from("<II", data, boff)
    expect(btype == CHUNK_BIN, "second chunk is not BIN")
    expect(blen % 4 == 0, "BIN chunk not padded")
    expect(boff + 8 + blen == len(data), "trailing bytes after BIN chunk")
    bin_data = data[boff + 8 : boff + 8 + blen]
    expect(gltf["asset"]["version"] == "2.0", "asset.version")
    expect(gltf["asset"]["generator"] == "comb tools/make_assets.py", "asset.generator")
    buf_len = gltf["buffers"][0]["byteLength"]
    expect(blen - 3 <= buf_len <= blen, "buffer byteLength inconsistent with BIN chunk")
    expect(bin_data[buf_len:] == b"\x00" * (blen - buf_len), "BIN padding not zero")
    expect(len(gltf["scenes"]) == 1 and gltf["scenes"][0]["nodes"] == [0], "scene")
    node = gltf["nodes"][0]
    expect(len(gltf["nodes"]) == 1 and node["mesh"] == 0, "node")
    expect(not any(k in node for k in ("matrix", "translation", "rotation", "scale")), "node transform")
    expect(len(gltf["meshes"]) == 1 and len(gltf["meshes"][0]["primitives"]) == 1, "mesh")
    prim = gltf["meshes"][0]["primitives"][0]
    expect(prim.get("mode", 4) == TRIANGLES, "primitive mode")
    attrs = prim["attributes"]

    pos, pacc = read_accessor(gltf, bin_data, attrs["POSITION"])
    nrm, nacc = read_accessor(gltf, bin_data, attrs["NORMAL"])
    uv, uacc = read_accessor(gltf, bin_data, attrs["TEXCOORD_0"])
    idx, iacc = read_accessor(gltf, bin_data, prim["indices"])
    nv = len(pos)
    expect(pacc["type"] == "VEC3" and pacc["componentType"] == FLOAT, "POSITION type")
    expect(nacc["type"] == "VEC3" and nacc["componentType"] == FLOAT, "NORMAL type")
    expect(uacc["type"] == "VEC2" and uacc["componentType"] == FLOAT, "TEXCOORD_0 type")
    expect(iacc["componentType"] in (5123, 5125) and iacc["type"] == "SCALAR", "index type")
    expect(len(nrm) == nv and len(uv) == nv, "attribute counts differ")
    expect(len(idx) % 3 == 0, "index count not a multiple of 3")
    expect(all(0 <= i < nv for i in idx), "index out of range")
    for k in range(3):
        expect(min(p[k] for p in pos) == pacc["min"][k], "POSITION min[%d]" % k)
        expect(max(p[k] for p in pos) == pacc["max"][k], "POSITION max[%d]" % k)
    for p in pos:
        expect(abs(math.sqrt(sum(c * c for c in p)) - 1.0) <= 1e-6, "position off radius 1: %r" % (p,))
    for n in nrm:
        expect(abs(math.sqrt(sum(c * c for c in n)) - 1.0) <= 1e-5, "normal not unit: %r" % (n,))
    for p, n in zip(pos, nrm):
        expect(sum(a * b for a, b in zip(p, n)) > 0.99999, "normal not radial")
    for (u, v), p in zip(uv, pos):
        expect(0.0 <= u <= 1.0 and 0.0 <= v <= 1.0, "uv out of [0,1]")
        expect(abs(math.cos(math.pi * v) - p[1]) <= 1e-6, "v does not match latitude")
        if abs(p[1]) < 1.0 - 1e-9:
            phi = 2.0 * math.pi * u
            st = math.sin(math.pi * v)
            expect(
                abs(-math.cos(phi) * st - p[0]) <= 1e-6 and abs(math.sin(phi) * st - p[2]) <= 1e-6,
                "u does not match longitude",
            )
    ntri = len(idx) // 3
    min_area2 = float("inf")
    for t in range(ntri):
        a, b, c = (pos[idx[3 * t + k]] for k in range(3))
        e1 = [b[k] - a[k] for k in range(3)]
        e2 = [c[k] - a[k] for k in range(3)]
        cr = (
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        )
        area2 = math.sqrt(sum(x * x for x in cr))
        min_area2 = min(min_area2, area2)
        centroid = [(a[k] + b[k] + c[k]) / 3.0 for k in range(3)]
        expect(sum(cr[k] * centroid[k] for k in range(3)) > 0.0, "triangle %d is not CCW from outside" % t)
    expect(min_area2 > 1e-6, "degenerate triangle")
    return nv, ntri


def check_png(path, expected_raw):
    with open(path, "rb") as fh:
        data = fh.read()
    expect(data[:8] == b"\x89PNG\r\n\x1a\n", "PNG signature")
    off = 8
    chunks = []
    while off < len(data):
        (n,) = struct.unpack_from(">I", data, off)
        kind = data[off + 4 : off + 8]
        payload = data[off + 8 : off + 8 + n]
        (crc,) = struct.unpack_from(">I", data, off + 8 + n)
        expect(crc == zlib.crc32(kind + payload) & 0xFFFFFFFF, "bad CRC in %r" % kind)
        chunks.append((kind, payload))
        off += 12 + n
    expect(off == len(data), "trailing bytes in PNG")
    kinds = [k for k, _ in chunks]
    expect(kinds == [b"IHDR", b"IDAT", b"IEND"], "chunk order %r" % kinds)
    w, h, depth, ctype, comp, filt, inter = struct.unpack(">IIBBBBB", chunks[0][1])
    expect((w, h, depth, ctype, comp, filt, inter) == (PNG_W, PNG_H, 8, 6, 0, 0, 0), "IHDR")
    raw = zlib.decompress(chunks[1][1])
    expect(len(raw) == h * (1 + 4 * w), "IDAT size")
    expect(raw == expected_raw, "decoded pixels differ from generated ones")
    alphas = []
    for y in range(h):
        row = raw[y * (1 + 4 * w) : (y + 1) * (1 + 4 * w)]
        expect(row[0] == 0, "filter type of row %d" % y)
        for x in range(w):
            r, g, b, a = row[1 + 4 * x : 5 + 4 * x]
            expect((r, g, b) == (GREY, GREY, GREY), "RGB not grey")
            alphas.append(a)
            u, v = (x + 0.5) / w, (y + 0.5) / h
            if v >= SOUTH_FADE_END or bald_r(u, v) <= 1.0:
                expect(a == 0, "alpha not 0 at pixel (%d,%d)" % (x, y))
    return alphas


# --------------------------------------------------------------------------


def sha256(path):
    with open(path, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="re-read and verify the written assets")
    args = ap.parse_args(argv)

    glb, nv, ntri = build_glb()
    write_atomic(GLB_PATH, glb)
    png, raw, alphas = build_png()
    write_atomic(PNG_PATH, png)

    nonzero = [a for a in alphas if a > 0]
    coverage = len(nonzero) / len(alphas)
    mean_alpha = sum(alphas) / (255.0 * len(alphas))
    print("sphere.glb: %d vertices, %d triangles, %d bytes" % (nv, ntri, len(glb)))
    print(
        "hairmap.png: %dx%d RGBA, alpha coverage (alpha > 0) %.6f, mean alpha/255 %.6f, "
        "alpha range where non-zero [%d, %d], %d bytes"
        % (PNG_W, PNG_H, coverage, mean_alpha, min(nonzero), max(nonzero), len(png))
    )

    if args.check:
        try:
            cnv, cntri = check_glb(GLB_PATH)
            expect((cnv, cntri) == (nv, ntri), "counts differ after re-read")
            calphas = check_png(PNG_PATH, raw)
            expect(calphas == alphas, "alpha differs after re-read")
        except CheckError as e:
            print("CHECK FAILED: %s" % e, file=sys.stderr)
            return 1
        print("check OK")
        print("sha256 %s  assets/sphere.glb" % sha256(GLB_PATH))
        print("sha256 %s  assets/hairmap.png" % sha256(PNG_PATH))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
