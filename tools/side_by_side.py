"""Two renders of one shot, tone-mapped alike, for the docs: comb's EXR and Cycles' EXR in, two PNG previews out.

In:  side_by_side.py COMB.exr CYCLES.exr OUT_COMB.png OUT_CYCLES.png [--width W] [--background B]
     Each EXR's `beauty` part (or its first part): linear, premultiplied RGBA.
     CYCLES.exr may be any second image; OUT_CYCLES.png may be - (not written).
Out: both over comb's preview background (linear 0.18, as `comb render --png`; or B), sRGB-encoded, box-filtered down to W
     pixels wide (default 960), and on stdout one JSON line with each image's mean luminance and their ratio.
Run with the venv tools/setup.sh makes: .venv/bin/python tools/side_by_side.py ...
"""

import json
import sys

import numpy as np
import OpenImageIO as oiio

BACKGROUND = 0.18


def beauty(path):
    inp = oiio.ImageInput.open(path)
    if inp is None:
        sys.exit(f"side_by_side.py: cannot open {path}: {oiio.geterror()}")
    index = 0
    while True:
        if inp.spec().get_string_attribute("name") == "beauty":
            break
        if not inp.seek_subimage(index + 1, 0):
            inp.seek_subimage(0, 0)
            break
        index += 1
    spec = inp.spec()
    names = list(spec.channelnames)
    pixels = np.asarray(inp.read_image("float")).reshape(spec.height, spec.width, len(names))
    inp.close()
    pick = lambda c: pixels[..., next(i for i, n in enumerate(names) if n == c or n.endswith("." + c))]
    return np.stack([pick("R"), pick("G"), pick("B"), pick("A")], axis=-1)


def preview(rgba, width, background):
    a = np.clip(rgba[..., 3:4], 0.0, 1.0)
    c = np.clip(rgba[..., :3] + (1.0 - a) * background, 0.0, 1.0)
    h, w = c.shape[:2]
    k = max(1, w // width)
    c = c[: h // k * k, : w // k * k].reshape(h // k, k, w // k, k, 3).mean(axis=(1, 3))
    srgb = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)
    return (srgb * 255.0 + 0.5).astype(np.uint8)


def save(path, img):
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(img.shape[1], img.shape[0], 3, oiio.UINT8))
    out.write_image(img)
    out.close()


def main():
    args = sys.argv[1:]
    width, background = 960, BACKGROUND
    for flag in ["--width", "--background"]:
        if flag in args:
            i = args.index(flag)
            if flag == "--width":
                width = int(args[i + 1])
            else:
                background = float(args[i + 1])
            del args[i : i + 2]
    if len(args) != 4:
        sys.exit(__doc__)
    comb, cycles = beauty(args[0]), beauty(args[1])
    lum = lambda x: float((0.2126 * x[..., 0] + 0.7152 * x[..., 1] + 0.0722 * x[..., 2]).mean())
    save(args[2], preview(comb, width, background))
    if args[3] != "-":
        save(args[3], preview(cycles, width, background))
    print(json.dumps({"comb": lum(comb), "cycles": lum(cycles), "ratio": lum(comb) / lum(cycles)}))


main()
