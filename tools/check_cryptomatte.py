"""Check the Cryptomatte layers of an EXR with OpenImageIO, hashing names with an independent MurmurHash3, as one JSON line.

Usage: .venv/bin/python tools/check_cryptomatte.py FILE.exr ALPHA_PART
Prints {"layers": {NAME: {"hash", "conversion", "manifest": [names], "manifest_hashes_ok", "ids_in_manifest",
"ranked", "ranks", "sum_error"}}}: the metadata of each `cryptomatte/<key>/` set (the Cryptomatte specification
v1.2), whether every manifest entry is the name's MurmurHash3_32 (exponent nudged off 0 and 255), whether every
nonzero ID in the pixels is in the manifest, whether coverage falls rank by rank, and max |sum of coverage - alpha|
against the part ALPHA_PART (its `.A` channel).
"""
import json
import struct
import sys

import numpy as np
import OpenImageIO as oiio


def murmur3_32(data: bytes, seed: int = 0) -> int:
    c1, c2, h = 0xCC9E2D51, 0x1B873593, seed
    rotl = lambda x, r: ((x << r) | (x >> (32 - r))) & 0xFFFFFFFF
    n = len(data) // 4
    for i in range(n):
        k = struct.unpack_from("<I", data, 4 * i)[0]
        k = (rotl((k * c1) & 0xFFFFFFFF, 15) * c2) & 0xFFFFFFFF
        h = (rotl(h ^ k, 13) * 5 + 0xE6546B64) & 0xFFFFFFFF
    tail = data[4 * n:]
    k = 0
    for i, b in enumerate(tail):
        k |= b << (8 * i)
    if tail:
        h ^= (rotl((k * c1) & 0xFFFFFFFF, 15) * c2) & 0xFFFFFFFF
    h ^= len(data)
    h ^= h >> 16
    h = (h * 0x85EBCA6B) & 0xFFFFFFFF
    h ^= h >> 13
    h = (h * 0xC2B2AE35) & 0xFFFFFFFF
    return h ^ (h >> 16)


def id_hex(name: str) -> str:
    h = murmur3_32(name.encode())
    e = (h >> 23) & 0xFF
    if e in (0, 255):
        h ^= 1 << 23
    return f"{h:08x}"


def parts(path):
    i = 0
    while True:
        buf = oiio.ImageBuf(path, i, 0)
        if buf.has_error:
            buf.geterror()
            return
        yield buf
        i += 1


def main() -> int:
    path, alpha_part = sys.argv[1], sys.argv[2]
    bufs = list(parts(path))
    alpha = None
    for b in bufs:
        if b.spec().getattribute("name") == alpha_part:
            names = list(b.spec().channelnames)
            alpha = b.get_pixels(oiio.FLOAT)[:, :, names.index(f"{alpha_part}.A")]
    if alpha is None:
        print(f"no part {alpha_part}", file=sys.stderr)
        return 1
    out = {}
    for b in bufs:
        spec = b.spec()
        meta = {a.name: a.value for a in spec.extra_attribs if a.name.startswith("cryptomatte/")}
        keys = {k.split("/")[1] for k in meta}
        part = spec.getattribute("name")
        for key in keys:
            name = meta.get(f"cryptomatte/{key}/name")
            if name != part:
                continue
            if key != f"{murmur3_32(name.encode()):08x}"[:7]:
                print(f"{name}: key {key} is not the name's hash", file=sys.stderr)
                return 1
            manifest = json.loads(meta.get(f"cryptomatte/{key}/manifest", "{}"))
            channels = list(spec.channelnames)
            px = b.get_pixels(oiio.FLOAT)
            sets = sorted({c.split(".")[0] for c in channels if c.startswith(name)})
            ids, covs = [], []
            for s in sets:
                for i, c in ((0, 1), (2, 3)):
                    ids.append(px[:, :, channels.index(f"{s}.{'RGBA'[i]}")])
                    covs.append(px[:, :, channels.index(f"{s}.{'RGBA'[c]}")])
            ids, covs = np.stack(ids), np.stack(covs)
            known = {int(v, 16) for v in manifest.values()}
            bits = ids.astype(np.float32).view(np.uint32)
            present = set(np.unique(bits[covs > 0]).tolist())
            out[name] = {
                "hash": meta.get(f"cryptomatte/{key}/hash"),
                "conversion": meta.get(f"cryptomatte/{key}/conversion"),
                "manifest": sorted(manifest),
                "manifest_hashes_ok": all(id_hex(n) == v for n, v in manifest.items()),
                "ids_in_manifest": present <= known,
                "ranked": bool(np.all(np.diff(covs, axis=0) <= 1e-7)),
                "ranks": int(ids.shape[0]),
                "sum_error": float(np.abs(covs.sum(axis=0) - alpha).max()),
            }
    print(json.dumps({"layers": out}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
