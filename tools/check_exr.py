"""Read an EXR back with OpenImageIO and describe it as one JSON line.

Usage: .venv/bin/python tools/check_exr.py FILE.exr
Prints {"parts": [{"name", "channels", "format", "width", "height", "finite", "min", "max"}, ...]}
and exits 0; exits 1 with the reason on stderr when OpenImageIO cannot read it.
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
        })
        index += 1
    inp.close()
    print(json.dumps({"parts": parts}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
