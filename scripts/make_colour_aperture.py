#!/usr/bin/python3
"""Makes examples/colour_aperture.png: a tricolour-filter aperture for examples/chromatic.yaml.

The pupil is covered by three colour filters, each passing its channel through its own disc: R's
disc left of the centre, G's in the middle, B's right (64 x 64 cells over the aperture's unit
square, 1 inside, 0 outside). Defocus with `aperture: {image: ..., colour: true}` scatters each
channel through its own disc, so a defocused light splits into three offset coloured discs, white
where all three overlap, as through the colour-filter apertures of depth-from-defocus cameras.

    /usr/bin/python3 scripts/make_colour_aperture.py [--out examples/colour_aperture.png]
"""

import argparse
import os

import numpy as np
import OpenImageIO as oiio

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CELLS = 64
RADIUS = 0.62  # of each disc, in the unit square's half width
OFFSET = 0.36  # R's and B's discs' centres from the aperture's centre


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "examples", "colour_aperture.png"))
    args = parser.parse_args()
    centres = (np.arange(CELLS) + 0.5) / (CELLS / 2) - 1
    u, v = np.meshgrid(centres, centres)
    masks = [(u - dx) ** 2 + v ** 2 <= RADIUS ** 2 for dx in (-OFFSET, 0.0, OFFSET)]
    pixels = np.stack(masks, axis=-1).astype(np.uint8) * 255
    out = oiio.ImageOutput.create(args.out)
    out.open(args.out, oiio.ImageSpec(CELLS, CELLS, 3, oiio.UINT8))
    out.write_image(pixels)
    out.close()


if __name__ == "__main__":
    main()
