"""Read an EXR back with OpenImageIO and describe it as one JSON line.

Usage: .venv/bin/python tools/check_exr.py FILE.exr
Prints {"parts": [{"name", "channels", "format", "width", "height", "finite", "min", "max", "mean", "attributes"}, ...],
"merged_channels": [...]} and exits 0; exits 1 with the reason on stderr when OpenImageIO cannot read it.
"attributes" holds every header attribute OpenImageIO reports (matrices as lists); "merged_channels" are the channel
names of every part of the display window's size appended into one image (what a single-part conversion holds).
"""
import json
import sys

import numpy as np
import OpenImageIO as oiio


def main() -> int:
    path = sys.argv[1]
    inp = oiio.ImageInput.open(path)
    if inp is None:
        print(f"OpenImageIO cannot open {path}: {oiio.geterror()}", file=sys.stderr)
        return 1
    parts = []
    index = 0
    while inp.seek_subimage(index, 0):
        spec = inp.spec()
        pixels = inp.read_image(oiio.FLOAT)
        if pixels is None:
            print(f"cannot read subimage {index}: {inp.geterror()}", file=sys.stderr)
            return 1
        fmts = [str(spec.channelformat(c)) for c in range(spec.nchannels)]
        attributes = {}
        for a in spec.extra_attribs:
            v = a.value
            attributes[a.name] = list(v) if isinstance(v, tuple) else v
        parts.append({
            "name": spec.getattribute("name") or "",
            "channels": list(spec.channelnames),
            "format": fmts,
            "width": spec.width,
            "height": spec.height,
            "finite": bool(np.isfinite(pixels).all()),
            "min": float(np.min(pixels)),
            "max": float(np.max(pixels)),
            "mean": [float(x) for x in np.mean(pixels.reshape(-1, spec.nchannels), axis=0)],
            "attributes": attributes,
        })
        index += 1
    inp.close()
    merged = None
    for i, p in enumerate(parts):
        if (p["width"], p["height"]) != (parts[0]["width"], parts[0]["height"]):
            continue
        buf = oiio.ImageBuf(path, i, 0)
        merged = buf if merged is None else oiio.ImageBufAlgo.channel_append(merged, buf)
    print(json.dumps({"parts": parts, "merged_channels": list(merged.spec().channelnames) if merged is not None else []}, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
