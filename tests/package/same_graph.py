"""The graph of examples/embed/embed.cpp through the installed Python module: the same plate as a
numpy array, the same nodes; its pixels go to the raw float32 file named by argv[1]."""
import sys

import numpy as np

import filmcomp

x = np.arange(320)
y = np.arange(180)
plate = np.empty((180, 320, 3), np.float32)
plate[..., 0] = (x % 8)[None, :] / 64
plate[..., 1] = (y % 8)[:, None] / 64
plate[..., 2] = 0.0625
plate[(y % 30 == 15)[:, None] & (x % 40 == 20)[None, :]] = [8.0, 6.0, 3.0]

g = filmcomp.GraphBuilder()
g.add_image("plate", plate)
g.add("film", "ToFilmSpace", in_="plate")
g.add("blur", "Defocus", in_="film", size=15, aperture={"blades": 6})
g.add("out", "FromFilmSpace", in_="blur")
pixels = filmcomp.Engine(g.build()).render("out").pixels
with open(sys.argv[1], "wb") as f:
    f.write(np.ascontiguousarray(pixels, np.float32).tobytes())
print(filmcomp.__file__)
