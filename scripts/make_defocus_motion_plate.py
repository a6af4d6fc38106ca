#!/usr/bin/python3
"""Makes the inputs of examples/defocus_motion.yaml: a moving bright object passing a still background.

examples/defocus_motion_plate.exr (R, G, B, Z): a far, still wall of small lights (Z = 30 m) on a
dim backdrop, and near it a row of five bright lamps on a dark bar (Z = 1.2 m, like a passing
tram's lights seen close), out of focus in front of the focus plane.
examples/defocus_motion_vectors.exr (u, v in px per frame, +v up): the lamps and their bar move
160 px per frame to the right and a little up; the wall stands still (0, 0).

Deterministic; 640 x 360 so the picture is quick to render.

    /usr/bin/python3 scripts/make_defocus_motion_plate.py
"""

import os

import numpy as np
import OpenImageIO as oiio

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
W, H = 640, 360
SPEED = (160.0, 12.0)  # u, v of the moving object, px per frame


def write(path, pixels, names):
    spec = oiio.ImageSpec(W, H, len(names), "float")
    spec.channelnames = tuple(names)
    out = oiio.ImageOutput.create(path)
    if not out or not out.open(path, spec) or not out.write_image(pixels.astype(np.float32)):
        raise SystemExit("cannot write " + path)
    out.close()


def main():
    y, x = np.mgrid[0:H, 0:W].astype(np.float64)
    rgb = np.zeros((H, W, 3))
    rgb[...] = 0.02 + 0.01 * ((x // 40 + y // 40) % 2)[..., None]  # a dim checkered wall
    depth = np.full((H, W), 30.0)
    # The wall's lights: a regular grid, warm and cool.
    for j in range(24, H, 48):
        for i in range(20, W, 40):
            colour = (0.6, 0.4, 0.2) if (i // 40 + j // 48) % 2 else (0.2, 0.35, 0.6)
            rgb[j, i] = colour
    vectors = np.zeros((H, W, 2))
    # The near object: a dark bar with five lamps, in the left half so its sweep stays in frame.
    bar = (x >= 120) & (x < 300) & (y >= 200) & (y < 230)
    rgb[bar] = (0.03, 0.03, 0.035)
    depth[bar] = 1.2
    vectors[bar] = SPEED
    for i in range(135, 300, 38):
        lamp = (np.abs(x - i) <= 1) & (np.abs(y - 214) <= 1)
        rgb[lamp] = (0.95, 0.6, 0.25)
    write(os.path.join(ROOT, "examples", "defocus_motion_plate.exr"), np.dstack([rgb, depth]), ["R", "G", "B", "Z"])
    write(os.path.join(ROOT, "examples", "defocus_motion_vectors.exr"), vectors, ["u", "v"])


if __name__ == "__main__":
    main()
