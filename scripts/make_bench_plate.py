#!/usr/bin/python3
"""The benchmarks' 4096x2160 plate: R, G, B noise 0.02-0.22 with ~0.1% HDR lights (8-48), Z a
ramp from 1 (left) to 10 (right), so a Defocus curve [[1, 0], [10, 128]] gives stains from 0 to
128 px across the frame. The same bytes every time (seeded).

    make_bench_plate.py OUT.exr [--type half|float] [--compression zip|none]
"""
import argparse

import numpy as np
import OpenImageIO as oiio


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--type", choices=["half", "float"], default="float")
    parser.add_argument("--compression", choices=["zip", "none"], default="none")
    args = parser.parse_args()
    w, h = 4096, 2160
    rng = np.random.default_rng(7)
    img = np.zeros((h, w, 4), np.float32)
    img[..., :3] = 0.02 + 0.2 * rng.random((h, w, 3), dtype=np.float32)
    lights = rng.random((h, w)) > 0.999
    img[lights, :3] = 8 + 40 * rng.random((int(lights.sum()), 1), dtype=np.float32)
    img[..., 3] = np.linspace(1, 10, w, dtype=np.float32)[None, :]
    spec = oiio.ImageSpec(w, h, 4, args.type)
    spec.channelnames = ("R", "G", "B", "Z")
    spec.attribute("compression", args.compression)
    out = oiio.ImageOutput.create(args.out)
    if not out or not out.open(args.out, spec) or not out.write_image(img) or not out.close():
        raise SystemExit("make_bench_plate.py: cannot write " + args.out + ": " + oiio.geterror())


if __name__ == "__main__":
    main()
