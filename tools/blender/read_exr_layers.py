"""Open an EXR in Blender (bpy, background) as its compositor does and list what it sees, as one JSON line.

Usage: .venv-blender/bin/python tools/blender/read_exr_layers.py FILE.exr [LAYER ...]
Prints {"type": "MULTILAYER" | ..., "default": [passes of the first layer], "layers": {LAYER: [passes] | null}}:
an Image node of a compositor node tree is pointed at the file, then at each named layer (null: Blender has none).
"""
import json
import os
import sys

import bpy


def main() -> int:
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    path, layers = args[0], args[1:]
    img = bpy.data.images.load(path)
    # Touch the pixels: Blender reads the file (and learns its layers) lazily.
    _ = len(img.pixels)
    tree = bpy.data.node_groups.new("comb_check", "CompositorNodeTree")
    node = tree.nodes.new("CompositorNodeImage")
    node.image = img
    passes = lambda: [o.name for o in node.outputs if o.enabled]
    out = {"type": img.type, "default": passes(), "layers": {}}
    for layer in layers:
        try:
            node.layer = layer
            out["layers"][layer] = passes()
        except TypeError:
            out["layers"][layer] = None
    print(json.dumps(out), flush=True)
    return 0


if __name__ == "__main__":
    # Leave without Blender's exit: its leak report (the compositor node's image user) would follow the JSON on stdout.
    os._exit(main())
