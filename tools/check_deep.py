"""Read a comb deep EXR back with OpenImageIO and the OpenEXR Python bindings and describe it as one JSON line.

Usage: .venv/bin/python tools/check_deep.py DEEP.exr [--flat FLAT.exr PART] [--plane Z R G B A]
          [--holdout HELD.exr PART] [--merge MERGED.exr PART]

Prints {"oiio": {...}, "openexr": {...}, "same_samples": bool, ...} and exits 0; exits 1 with the reason on stderr
when either library cannot read the file.
  --flat      max |OIIO flatten(deep) - FLAT's part PART| over R, G, B, A ("flatten_error").
  --plane     a synthetic deep plane (one point sample per pixel at depth Z, premultiplied R G B A), then
  --holdout   max |flatten(deep_holdout(deep, plane)) - HELD's part PART| ("holdout_error"): the hair held out
              by the plane, as comb renders it with camera.far = Z;
  --merge     max |flatten(deep_merge(deep, plane)) - (MERGED's part PART over the plane)| ("merge_error").
Holdout and merge errors leave out the pixels with a sample within 1e-4 x Z of the plane, where the plane and a clip
at Z may round either way ("boundary_pixels" counts them).
"""
import json
import sys

import numpy as np
import OpenImageIO as oiio


def flat_part(path, name):
    """RGBA float pixels of the part named `name` (channels `name.R` ... or bare R ...)."""
    index = 0
    while True:
        buf = oiio.ImageBuf(path, index, 0)
        if buf.has_error:
            buf.geterror()
            raise SystemExit(f"{path}: no part named {name}")
        spec = buf.spec()
        if spec.getattribute("name") == name:
            names = list(spec.channelnames)
            px = buf.get_pixels(oiio.FLOAT)
            pick = [names.index(f"{name}.{c}") if f"{name}.{c}" in names else names.index(c) for c in "RGBA"]
            return px[:, :, pick]
        index += 1


def flatten_rgba(deep):
    flat = oiio.ImageBufAlgo.flatten(deep)
    if flat.has_error:
        raise SystemExit(f"flatten: {flat.geterror()}")
    names = list(flat.spec().channelnames)
    return flat.get_pixels(oiio.FLOAT)[:, :, [names.index(c) for c in "RGBA"]]


def plane_like(deep, z, rgba):
    """A deep image of deep's size and channels: one point sample per pixel at depth z."""
    spec = oiio.ImageSpec(deep.spec())
    plane = oiio.ImageBuf(spec)
    names = list(spec.channelnames)
    values = {"R": rgba[0], "G": rgba[1], "B": rgba[2], "A": rgba[3], "Z": z, "ZBack": z}
    d = plane.deepdata()
    for y in range(spec.height):
        for x in range(spec.width):
            plane.set_deep_samples(x, y, 0, 1)
            for c, n in enumerate(names):
                plane.set_deep_value(x, y, 0, c, 0, float(values[n]))
    return plane


def main() -> int:
    args = sys.argv[1:]
    path = args.pop(0)
    out = {}
    deep = oiio.ImageBuf(path)
    spec = deep.spec()
    if deep.has_error or not deep.deep:
        print(f"OpenImageIO cannot read {path} as deep: {deep.geterror()}", file=sys.stderr)
        return 1
    dd = deep.deepdata()
    counts = np.array([dd.samples(p) for p in range(dd.pixels)])
    zc = list(spec.channelnames).index("Z")
    oiio_z = np.array([dd.deep_value(p, zc, s) for p in range(dd.pixels) for s in range(dd.samples(p))], dtype=np.float64)
    sorted_ok = all(np.all(np.diff([dd.deep_value(p, zc, s) for s in range(dd.samples(p))]) >= 0) for p in range(dd.pixels) if dd.samples(p) > 1)
    out["oiio"] = {
        "deep": bool(deep.deep),
        "channels": list(spec.channelnames),
        "formats": [str(spec.channelformat(c)) for c in range(spec.nchannels)],
        "width": spec.width,
        "height": spec.height,
        "samples": int(counts.sum()),
        "max_samples": int(counts.max()) if counts.size else 0,
        "sorted": bool(sorted_ok),
        "compression": spec.getattribute("compression"),
        "worldToNDC": list(spec.getattribute("worldToNDC") or []),
    }
    try:
        import OpenEXR
    except ImportError as e:
        print(f"the OpenEXR Python bindings are missing: {e}", file=sys.stderr)
        return 1
    with OpenEXR.File(path) as f:
        part = f.parts[0]
        ch = part.channels
        z = ch["Z"].pixels
        ex_counts = np.array([len(v) if v is not None else 0 for v in z.ravel()])
        ex_z = np.concatenate([np.asarray(v, dtype=np.float64) for v in z.ravel() if v is not None and len(v)]) if ex_counts.sum() else np.zeros(0)
        out["openexr"] = {"type": str(part.type()), "channels": sorted(ch.keys()), "samples": int(ex_counts.sum()), "header_keys": sorted(part.header.keys())}
    out["same_samples"] = bool(np.array_equal(ex_counts, counts) and np.array_equal(ex_z, oiio_z))
    while args:
        flag = args.pop(0)
        if flag == "--flat":
            flat, name = args.pop(0), args.pop(0)
            out["flatten_error"] = float(np.abs(flatten_rgba(deep) - flat_part(flat, name)).max())
        elif flag == "--plane":
            z = float(args.pop(0))
            rgba = [float(args.pop(0)) for _ in range(4)]
            plane = plane_like(deep, z, rgba)
            near = np.zeros(dd.pixels, dtype=bool)
            for p in range(dd.pixels):
                near[p] = any(abs(dd.deep_value(p, zc, s) - z) <= 1e-4 * z for s in range(dd.samples(p)))
            keep = ~near.reshape(spec.height, spec.width)
            out["boundary_pixels"] = int(near.sum())
        elif flag == "--holdout":
            held, name = args.pop(0), args.pop(0)
            result = oiio.ImageBufAlgo.deep_holdout(deep, plane)
            out["holdout_error"] = float(np.abs(flatten_rgba(result) - flat_part(held, name))[keep].max())
        elif flag == "--merge":
            merged, name = args.pop(0), args.pop(0)
            result = oiio.ImageBufAlgo.deep_merge(deep, plane)
            front = flat_part(merged, name)
            expected = front + (1.0 - front[:, :, 3:4]) * np.array(rgba, dtype=np.float32)
            out["merge_error"] = float(np.abs(flatten_rgba(result) - expected)[keep].max())
        else:
            print(f"unknown argument {flag}", file=sys.stderr)
            return 1
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
