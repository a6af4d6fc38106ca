# filmcomp from Python: a graph built around a numpy array, defocused, pixels read back.
#   PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 examples/embed/embed.py
import numpy as np

import filmcomp

# A dark plate with one bright light at x = 160, y = 90 (row 0 of the array is the top, y = 0).
plate = np.full((180, 320, 3), 0.02, np.float32)
plate[90, 160] = [40.0, 30.0, 15.0]

g = filmcomp.GraphBuilder()
g.add_image("plate", plate)  # channels R, G, B
g.add("film", "ToFilmSpace", in_="plate", curve={"gamma": 2.2})  # in_= sets the parameter `in`
g.add("blur", "Defocus", in_="film", size=21, aperture={"blades": 6})
g.add("out", "FromFilmSpace", in_="blur")

engine = filmcomp.Engine(g.build())
image = engine.render("out", region=(140, 70, 180, 110))  # (x0, y0, x1, y1): only what it needs
pixels = image.pixels  # 40 x 40 x 3 float32; pixels[row, column] is pixel (140 + column, 70 + row)
print("channels", image.channels, "shape", pixels.shape)
print("inside the bokeh", pixels[20, 25], "outside it", pixels[20, 35])
print("tiles computed by blur:", engine.stats["nodes"]["blur"]["tiles"])
