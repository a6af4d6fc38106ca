#!/usr/bin/python3
"""What accuracy costs in time: every Defocus quality level on fixed test frames (issue 5).

Renders deterministic test frames through ToFilmSpace -> Defocus -> FromFilmSpace -> Write (EXR,
float, compression none) at every quality level and a few stain sizes, times the Defocus node and
compares each result with `quality: exact`:

  frame           the test frame (generated here with numpy from a fixed seed)
  max_diameter    the largest stain diameter in px (the depth -> diameter curve is scaled to it)
  quality         exact | reference | multires | preview, and levels16 / levels32 (= exact with
                  `levels: 16` / `levels: 32` instead of the paper's 256 precomputed stains)
  seconds         CPU seconds spent in the Defocus node's own code, summed over all threads
                  (the node's "seconds" in --stats)
  speedup_vs_exact  exact's seconds / this row's seconds
  psnr_db         PSNR against exact on tonemapped RGB, x / (1 + x) per channel (peak 1)
  ssim            SSIM against exact on the same tonemapped RGB (Gaussian window, sigma 1.5,
                  11 taps, K1 0.01, K2 0.03; mean over R, G, B and the pixels whose window fits)
  bokeh_iou       intersection over union of the highlight masks (linear Rec.709 luminance > 1)
                  against exact's, since PSNR hides shape errors
  wall_seconds    wall-clock seconds of the whole render (read, film space, defocus, write)
  threads         worker threads (all cores)
  note            why a row has no numbers (skipped), or the largest deviation of reference

Writes accuracy_vs_time.csv, .png (speed-up against PSNR, one line per diameter) and .md (the
table, the machine, the date and which level to pick when) into docs/ (or --out DIR), and prints
the table.

    /usr/bin/python3 scripts/accuracy_vs_time.py [--quick] [--out DIR] [--cli PATH] [--threads N]

--quick runs a small subset (a 512x270 frame, diameters 16 and 32) in a few seconds; the test
tests/scripts/test_accuracy_vs_time.py uses it.
"""

import argparse
import csv
import datetime
import json
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np
import OpenImageIO as oiio

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SEED = 5_2005

# Quality rows: name -> Defocus parameter overrides.
QUALITIES = {
    "exact": {},
    "reference": {"quality": "reference"},
    "multires": {"quality": "multires"},
    "preview": {"quality": "preview"},
    "levels16": {"levels": 16},
    "levels32": {"levels": 32},
}
FULL = {"frames": ["highlights", "city"], "width": 2048, "height": 1080, "diameters": [16, 64, 128],
        "qualities": list(QUALITIES), "repeats": 3}
QUICK = {"frames": ["highlights"], "width": 512, "height": 270, "diameters": [16, 32],
         "qualities": ["exact", "multires", "preview", "reference"], "repeats": 1}
# A reference render estimated to take longer than this (wall seconds) is skipped.
REFERENCE_BUDGET = 120.0
HIGHLIGHT = 1.0  # linear luminance above which a pixel belongs to a highlight (bokeh) mask
# The PSNR floors tests/quality/test_quality_levels.cpp enforces on its small frames (dB).
TEST_FLOORS = {"multires": 38.0, "preview": 28.0, "levels16": 30.0}

COLUMNS = ["frame", "max_diameter", "quality", "seconds", "speedup_vs_exact", "psnr_db", "ssim", "bokeh_iou",
           "wall_seconds", "process_cpu_seconds", "threads", "note"]


# ---- The test frame --------------------------------------------------------------------------

def smooth_noise(rng, h, w, cell):
    """Value noise: random values on a grid of `cell` px, bilinearly interpolated, in [0, 1)."""
    gh, gw = h // cell + 2, w // cell + 2
    g = rng.random((gh, gw))
    y = np.arange(h) / cell
    x = np.arange(w) / cell
    y0, x0 = np.floor(y).astype(int), np.floor(x).astype(int)
    fy, fx = (y - y0)[:, None], (x - x0)[None, :]
    a = g[y0][:, x0]
    b = g[y0][:, x0 + 1]
    c = g[y0 + 1][:, x0]
    d = g[y0 + 1][:, x0 + 1]
    return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d)


def highlight_plate(width, height):
    """The highlight-rich plate: RGB (scene-linear, HDR lights) and Z (a left-to-right ramp).

    A dark textured background (0.005 to 0.08), some mid-tone rectangles and discs (0.1 to 0.5),
    and a few hundred small HDR point lights (1 to 3 px, values 4 to 60) of various colours. Z goes
    from 1 at the left edge to 10 at the right, plus a gentle vertical wobble so that stain sizes
    vary inside a column too. Everything comes from a fixed seed: the same frame on every run.
    """
    rng = np.random.default_rng(SEED)
    s = width / 2048.0  # sizes below are for a 2048-wide frame
    rgb = np.empty((height, width, 3), np.float64)
    tint = np.array([0.9, 1.0, 1.25])
    tex = 0.6 * smooth_noise(rng, height, width, max(2, int(64 * s))) + 0.4 * smooth_noise(rng, height, width, max(2, int(6 * s)))
    fine = rng.random((height, width))
    rgb[:] = (0.005 + 0.06 * tex + 0.015 * fine)[..., None] * tint
    yy, xx = np.mgrid[0:height, 0:width]
    # Mid-tone shapes.
    for i in range(int(round(40 * max(s, 0.25)))):
        colour = rng.uniform(0.1, 0.5) * rng.uniform(0.6, 1.0, 3)
        cx, cy = rng.uniform(0, width), rng.uniform(0, height)
        r = rng.uniform(20, 110) * s
        if i % 2:
            m = (np.abs(xx - cx) < r) & (np.abs(yy - cy) < r * rng.uniform(0.3, 1.0))
        else:
            m = (xx - cx) ** 2 + (yy - cy) ** 2 < r * r
        rgb[m] = colour
    # Point lights: sodium, white, red, blue, green, magenta.
    palette = np.array([[1.0, 0.55, 0.15], [1.0, 1.0, 0.95], [1.0, 0.12, 0.08], [0.2, 0.4, 1.0],
                        [0.2, 1.0, 0.35], [1.0, 0.2, 0.85]])
    n_lights = int(round(400 * (width * height) / (2048 * 1080)))
    for _ in range(max(n_lights, 40)):
        x, y = int(rng.integers(0, width)), int(rng.integers(0, height))
        size = int(rng.choice([1, 1, 1, 2, 2, 3]))
        value = rng.uniform(4, 60) * palette[rng.integers(0, len(palette))]
        rgb[y:y + size, x:x + size] = value
    z = 1.0 + 9.0 * xx / (width - 1) + 0.3 * np.sin(yy * (2 * np.pi / max(height, 1)) * 3)
    return rgb.astype(np.float32), z.astype(np.float32)


def depth_curve(max_diameter):
    """Depth -> diameter: sharp at depth 4 (a third of the way across), `max_diameter` px at the
    near (left) and far (right) edges; the 0.3 wobble of Z is absorbed by the constant ends."""
    d = float(max_diameter)
    return [[1.3, d], [4.0, 0.0], [9.7, d]]


def city_plate():
    """The examples' night-city street (scripts/make_example_plate.py, 1280x720, Z in metres)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("make_example_plate", os.path.join(ROOT, "scripts", "make_example_plate.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    rgb, z, _ = module.make_plate(1280, 720)
    return rgb.astype(np.float32), z.astype(np.float32)


# examples/defocus.yaml's curve: sharp at the sign 9 m away, 60 px on the bollard at 1.4 m.
CITY_CURVE = [[1.4, 60], [3, 36], [6, 12], [9, 0], [12, 6], [20, 18], [35, 30], [60, 42]]

# name -> (plate maker, depth curve for a max diameter, description for the Markdown)
FRAMES = {
    "highlights": (highlight_plate, depth_curve,
                   "%(size)s, generated here with numpy from a fixed seed: a dark textured background, mid-tone "
                   "rectangles and discs, and about %(lights)d small HDR point lights (1 to 3 px, values 4 to 60) "
                   "of six colours; Z ramps from 1 (left) to 10 (right). The curve `[[1.3, D], [4, 0], [9.7, D]]` "
                   "is sharp a third of the way across and reaches the max diameter D at both edges, so every "
                   "stain size from 0 to D occurs."),
    "city": (city_plate, lambda d: [[z, v * d / 60.0] for z, v in CITY_CURVE],
             "1280x720, the examples' synthetic night-city street (`scripts/make_example_plate.py`: 98 HDR "
             "lights, festoon bulbs in the foreground, Z 1.4 to 60 m) with `examples/defocus.yaml`'s depth "
             "curve scaled so that its 60 px become D: sharp at 9 m, D on the bollard at 1.4 m, 0.7 D on "
             "the skyline."),
}


def write_plate(path, rgb, z):
    h, w = z.shape
    spec = oiio.ImageSpec(w, h, 4, oiio.FLOAT)
    spec.channelnames = ("R", "G", "B", "Z")
    spec.attribute("compression", "none")
    out = oiio.ImageOutput.create(path)
    if not out or not out.open(path, spec):
        raise RuntimeError("cannot write " + path + ": " + oiio.geterror())
    out.write_image(np.dstack([rgb, z]).astype(np.float32))
    out.close()


def read_rgb(path):
    """R, G, B of an EXR as float64 (H, W, 3). ImageInput, not ImageBuf: the image cache behind
    ImageBuf could hand back an earlier file of the same name."""
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise RuntimeError("cannot read " + path + ": " + oiio.geterror())
    names = list(inp.spec().channelnames)
    px = inp.read_image(0, 0, 0, len(names), oiio.FLOAT)
    inp.close()
    if px is None:
        raise RuntimeError("cannot read " + path + ": " + oiio.geterror())
    return np.asarray(px, np.float64)[..., [names.index(c) for c in ("R", "G", "B")]]


# ---- Metrics ---------------------------------------------------------------------------------

def tonemap(rgb):
    x = np.maximum(rgb, 0.0)
    return x / (1.0 + x)


def psnr(a, b):
    mse = float(np.mean((tonemap(a) - tonemap(b)) ** 2))
    return math.inf if mse == 0 else 10.0 * math.log10(1.0 / mse)


def _gaussian_valid(img, taps=11, sigma=1.5):
    """Separable Gaussian filter of an (H, W, C) image, 'valid' part only."""
    k = np.exp(-0.5 * ((np.arange(taps) - (taps - 1) / 2) / sigma) ** 2)
    k /= k.sum()
    h, w = img.shape[:2]
    rows = sum(k[i] * img[i:h - taps + 1 + i] for i in range(taps))
    return sum(k[i] * rows[:, i:w - taps + 1 + i] for i in range(taps))


def ssim(a, b):
    """Wang et al. 2004 SSIM on tonemapped RGB (dynamic range 1), mean over channels and pixels."""
    x, y = tonemap(a), tonemap(b)
    c1, c2 = 0.01 ** 2, 0.03 ** 2
    mx, my = _gaussian_valid(x), _gaussian_valid(y)
    sxx = _gaussian_valid(x * x) - mx * mx
    syy = _gaussian_valid(y * y) - my * my
    sxy = _gaussian_valid(x * y) - mx * my
    m = ((2 * mx * my + c1) * (2 * sxy + c2)) / ((mx * mx + my * my + c1) * (sxx + syy + c2))
    return float(np.mean(m))


def highlight_mask(rgb):
    return rgb @ np.array([0.2126, 0.7152, 0.0722]) > HIGHLIGHT


def bokeh_iou(a, b):
    ma, mb = highlight_mask(a), highlight_mask(b)
    union = np.count_nonzero(ma | mb)
    return 1.0 if union == 0 else np.count_nonzero(ma & mb) / union


# ---- Rendering -------------------------------------------------------------------------------

def yaml_value(v):
    return json.dumps(v)  # JSON is YAML


def write_scene(path, plate, out, curve):
    with open(path, "w") as f:
        f.write("filmcomp: 1\nnodes:\n")
        f.write("  - {id: plate, type: Read, file: %s}\n" % yaml_value(plate))
        f.write("  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}\n")
        f.write("  - {id: blur, type: Defocus, in: film, curve: {points: %s}, aperture: {blades: 6, rotation: 15, roundness: 0.2}}\n"
                % yaml_value(curve))
        f.write("  - {id: back, type: FromFilmSpace, in: blur}\n")
        f.write("  - {id: exr, type: Write, in: back, file: %s, bits: float, compression: none}\n" % yaml_value(out))


def render(cli, scene, out_exr, overrides, threads, tile_size):
    """One render: (Defocus node seconds, wall seconds, CPU seconds of the process)."""
    stats = out_exr + ".stats.json"
    cmd = [cli, "render", scene, "--threads", str(threads), "--tile-size", str(tile_size), "--stats", stats, "--quiet",
           "--set", "exr.file=" + yaml_value(out_exr)]
    for key, value in overrides.items():
        cmd += ["--set", "blur.%s=%s" % (key, value)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError("%s failed (%d):\n%s%s" % (" ".join(cmd), proc.returncode, proc.stdout, proc.stderr))
    with open(stats) as f:
        st = json.load(f)
    os.remove(stats)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return st["nodes"]["blur"]["seconds"], wall, cpu


# ---- The run ---------------------------------------------------------------------------------

def machine():
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return cpu, os.cpu_count() or 1


def load_average():
    try:
        return os.getloadavg()[0]
    except OSError:
        return float("nan")


def run(cfg, cli, threads, tile_size, repeats, work, log):
    """Renders every (frame, diameter, quality); returns the rows (dicts keyed by COLUMNS)."""
    rows = []
    for frame in cfg["frames"]:
        make, curve, _ = FRAMES[frame]
        rgb, z = make(cfg["width"], cfg["height"]) if frame == "highlights" else make()
        plate = os.path.join(work, frame + ".exr")
        write_plate(plate, rgb, z)
        reference_wall = {}  # diameter -> wall seconds of the reference render
        for d in cfg["diameters"]:
            scene = os.path.join(work, "%s_%d.yaml" % (frame, d))
            write_scene(scene, plate, os.path.join(work, "unused.exr"), curve(d))
            qualities = ["exact"] + [q for q in cfg["qualities"] if q != "exact"]
            here = {q: {"frame": frame, "max_diameter": d, "quality": q, "threads": threads, "note": ""} for q in qualities}
            times = {q: [] for q in qualities}
            exact = None
            for q in qualities:
                row = here[q]
                if q == "reference" and reference_wall:
                    # Brute force costs in proportion to the stain area.
                    known = max(reference_wall)
                    estimate = reference_wall[known] * (d / known) ** 2
                    if estimate > REFERENCE_BUDGET:
                        row["note"] = "skipped: estimated %.0f s wall (%.1f s at %d px, times the area)" % (
                            estimate, reference_wall[known], known)
                        log("%-10s %4d %-9s %s" % (frame, d, q, row["note"]))
                        continue
                out = os.path.join(work, "%s_%d_%s.exr" % (frame, d, q))
                times[q].append(render(cli, scene, out, QUALITIES[q], threads, tile_size))
                if q == "reference":
                    reference_wall[d] = times[q][0][1]
                img = read_rgb(out)
                os.remove(out)
                if q == "exact":
                    exact = img
                    row.update(psnr_db=math.inf, ssim=1.0, bokeh_iou=1.0)
                else:
                    row.update(psnr_db=psnr(img, exact), ssim=ssim(img, exact), bokeh_iou=bokeh_iou(img, exact))
                if q == "reference":
                    rel = np.abs(img - exact) / np.maximum(np.abs(exact), 1e-6)
                    row["note"] = "one run; max relative difference to exact %.2g" % float(rel.max())
            # More timing runs, interleaved so that other load on the machine hits every level alike;
            # the minimum is the least disturbed. Reference is timed once.
            for _ in range(repeats - 1):
                for q in qualities:
                    if q != "reference" and times[q]:
                        out = os.path.join(work, "%s_%d_%s.exr" % (frame, d, q))
                        times[q].append(render(cli, scene, out, QUALITIES[q], threads, tile_size))
                        os.remove(out)
            for q in qualities:
                if times[q]:
                    node, wall, cpu = (min(t[i] for t in times[q]) for i in range(3))
                    here[q].update(seconds=node, wall_seconds=wall, process_cpu_seconds=cpu)
                    log("%-10s %4d %-9s %8.2f s in Defocus %7.2f s wall %7.2f s process CPU (min of %d)"
                        % (frame, d, q, node, wall, cpu, len(times[q])))
            for q in qualities:
                if "seconds" in here[q]:
                    s = here[q]["seconds"]
                    here[q]["speedup_vs_exact"] = here["exact"]["seconds"] / s if s > 0 else math.inf
                rows.append(here[q])
    return rows


def fmt(v, key):
    if v is None or v == "":
        return ""
    if isinstance(v, str):
        return v
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    if key in ("seconds", "wall_seconds", "process_cpu_seconds"):
        return "%.3f" % v
    if key in ("speedup_vs_exact", "psnr_db"):
        return "%.2f" % v
    if key in ("ssim", "bokeh_iou"):
        return "%.4f" % v
    return str(v)


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([fmt(r.get(k), k) for k in COLUMNS])


def table_lines(rows, markdown):
    keys = [k for k in COLUMNS if k != "threads"]
    cells = [[fmt(r.get(k), k) for k in keys] for r in rows]
    if markdown:
        out = ["| " + " | ".join(keys) + " |", "|" + "|".join(" --- " for _ in keys) + "|"]
        out += ["| " + " | ".join(c) + " |" for c in cells]
        return out
    widths = [max(len(k), *(len(c[i]) for c in cells)) for i, k in enumerate(keys)]
    line = lambda c: "  ".join(s.ljust(widths[i]) for i, s in enumerate(c)).rstrip()
    return [line(keys)] + [line(c) for c in cells]


def plot(path, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    done = [r for r in rows if "seconds" in r]
    finite = [r["psnr_db"] for r in done if math.isfinite(r["psnr_db"])]
    inf_x = math.ceil((max(finite) if finite else 60.0) / 5.0) * 5.0 + 10.0  # where PSNR inf is drawn
    frames = list(dict.fromkeys(r["frame"] for r in done))
    diameters = sorted({r["max_diameter"] for r in done})
    colours = dict(zip(diameters, ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]))
    styles = dict(zip(frames, [("o", "-"), ("s", "--"), ("^", ":")]))
    fig, ax = plt.subplots(figsize=(11, 6.8), dpi=110)
    for frame in frames:
        for d in diameters:
            pts = [r for r in done if r["frame"] == frame and r["max_diameter"] == d]
            if not pts:
                continue
            x_of = lambda r: r["psnr_db"] if math.isfinite(r["psnr_db"]) else inf_x
            pts.sort(key=x_of)
            xs, ys = [x_of(r) for r in pts], [r["speedup_vs_exact"] for r in pts]
            marker, ls = styles[frame]
            label = "%s, max diameter %d px" % (frame, d) if len(frames) > 1 else "max diameter %d px" % d
            ax.plot(xs, ys, marker=marker, ls=ls, color=colours[d], label=label)
            for r, x, y in zip(pts, xs, ys):
                if math.isinf(r["psnr_db"]) and r["quality"] != "exact":
                    text = r["quality"] + " (= exact)"
                else:
                    text = r["quality"]
                ax.annotate(text, (x, y), textcoords="offset points", xytext=(5, 3), fontsize=7.5, color=colours[d])
    ax.set_yscale("log")
    ax.set_xlabel("PSNR against exact, dB (tonemapped RGB x/(1+x)); inf: identical to exact")
    ax.set_ylabel("speed-up of the Defocus node over exact")
    ticks = [t for t in ax.get_xticks() if ax.get_xlim()[0] <= t < inf_x - 4]
    ax.set_xticks(ticks + [inf_x])
    ax.set_xticklabels(["%g" % t for t in ticks] + ["inf"])
    ax.axhline(1.0, color="0.6", lw=0.8, zorder=0)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title("Defocus: what accuracy costs in time (up and right is better)")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _series(rows, frame, q, key, unit="", digits=1):
    """'a at 16 px, b at 64 px, ...' for one frame and level."""
    out = []
    for r in rows:
        if r["frame"] == frame and r["quality"] == q and "seconds" in r:
            v = r[key]
            text = "inf" if math.isinf(v) else ("%.*f%s" % (digits, v, unit))
            out.append("%s at %d px" % (text, r["max_diameter"]))
    return ", ".join(out) if out else "n/a"


def advice(rows):
    """The "which level to pick when" paragraphs, with the measured numbers."""
    frames = list(dict.fromkeys(r["frame"] for r in rows))
    out = []
    for frame in frames:
        out.append("*%s*: multires %s speed-up, PSNR %s, bokeh IoU %s; preview %s, PSNR %s, IoU %s; "
                   "levels16 %s, PSNR %s; levels32 %s, PSNR %s; reference %s."
                   % (frame, _series(rows, frame, "multires", "speedup_vs_exact", "x"),
                      _series(rows, frame, "multires", "psnr_db", " dB"),
                      _series(rows, frame, "multires", "bokeh_iou", "", 2),
                      _series(rows, frame, "preview", "speedup_vs_exact", "x"),
                      _series(rows, frame, "preview", "psnr_db", " dB"),
                      _series(rows, frame, "preview", "bokeh_iou", "", 2),
                      _series(rows, frame, "levels16", "speedup_vs_exact", "x"),
                      _series(rows, frame, "levels16", "psnr_db", " dB"),
                      _series(rows, frame, "levels32", "speedup_vs_exact", "x"),
                      _series(rows, frame, "levels32", "psnr_db", " dB"),
                      _series(rows, frame, "reference", "speedup_vs_exact", "x", 2)))
    return out


ADVICE = """\
- **exact** (the default) for finals. It is the paper's method, and its cost grows only with the stain
  height, so even 128 px stains take a few seconds per 2K frame here.
- **reference** is only a test oracle. It gives the same bits as exact at a small fraction of the
  speed, and the fraction shrinks as stains grow (the cost grows with the stain area).
- **multires** for large defocus (stains well above 32 px), when a few dB can go. It is bit for bit exact
  below 32 px, so it buys nothing there (any difference in those rows is timing noise). Above 32 px it
  scatters coarse stains: the bokeh come out with 2 to 4 px stair-stepped edges, grown by up to one
  coarse cell, because film space lets any partial coverage of a bright light win over the dark around it
  (see the IoU). Use it where those edges do not show, e.g. on soft backgrounds, or for temp renders.
- **preview** for interactive look-development and framing, never for finals. It is the
  fastest at large stains, but its bokeh are visibly blocky (16 to 19 dB at 64 px and more).
  At small stains it gains little or nothing over exact.
- **levels**: keep the paper's 256. Fewer levels make no render faster, because the cost is set by
  the stain sizes and not by how many precomputed stains there are. They only round the sizes more
  coarsely, which costs accuracy, and more so as stains grow (levels16 and levels32 in the table).
"""


def write_md(path, rows, cfg, threads, tile_size, repeats, elapsed, loads, quick):
    cpu, cores = machine()
    today = datetime.date.today().isoformat()
    lights = int(round(400 * cfg["width"] * cfg["height"] / (2048 * 1080)))
    lines = [
        "# Defocus: what accuracy costs in time",
        "",
        "Made by `scripts/accuracy_vs_time.py%s` on %s: %s, %d cores (`nproc`), %d threads (all cores), tile "
        "size %d. The whole run took %.0f s. The machine was shared: the 1-minute load average was %.1f at "
        "the start and %.1f at the end, so the timings are the minimum of %d interleaved runs (reference: one run)."
        % (" --quick" if quick else "", today, cpu, cores, threads, tile_size, elapsed, loads[0], loads[1], repeats),
        "",
        "Test frames. Each render is Read -> ToFilmSpace (gamma 2.2) -> Defocus (6 blades, rotation 15, "
        "roundness 0.2, binary stains) -> FromFilmSpace -> Write (float EXR, compression none).",
        "",
    ]
    for frame in cfg["frames"]:
        desc = FRAMES[frame][2] % {"size": "%dx%d" % (cfg["width"], cfg["height"]), "lights": lights} \
            if frame == "highlights" else FRAMES[frame][2]
        lines.append("- `%s`: %s" % (frame, desc))
    lines += [
        "",
        "Columns:",
        "",
        "- `seconds`: time in the Defocus node's own code, summed over the threads (node `blur`'s `seconds` "
        "in `--stats`). The engine measures it with a steady clock per tile, so it is CPU time only while "
        "no other process takes the cores. `speedup_vs_exact` is exact's seconds over the row's.",
        "- `wall_seconds`: the whole render, reading and writing included. `process_cpu_seconds`: the CPU "
        "time of the whole filmcomp process (user + system, from `getrusage`).",
        "- `psnr_db`, `ssim`: against `exact`, on tonemapped RGB x/(1+x) (peak 1). SSIM is the Gaussian-"
        "window SSIM of Wang et al. (11 taps, sigma 1.5, K1 0.01, K2 0.03), averaged over R, G and B.",
        "- `bokeh_iou`: the intersection over union of the highlight masks (linear Rec.709 luminance > %g) "
        "against exact's. PSNR hides shape errors; this shows them." % HIGHLIGHT,
        "- `levels16`, `levels32`: exact with `levels: 16` or `levels: 32` instead of the paper's 256 "
        "precomputed stains. `preview` uses 32 levels of its own.",
        "- `reference` is skipped when the estimate from the previous diameter (scaled by the stain area) "
        "exceeds %.0f s wall. The `note` column says so." % REFERENCE_BUDGET,
        "",
    ]
    lines += table_lines(rows, markdown=True)
    lines += ["", "![speed-up against PSNR](accuracy_vs_time.png)", "", "## Which level to pick when", ""]
    lines += [ADVICE, "The measured numbers behind this:", ""]
    lines += ["- " + a for a in advice(rows)]
    lines += [
        "",
        "## Error bounds the tests enforce",
        "",
        "`tests/quality/test_quality_levels.cpp` renders small frames of the same kind (256x160, lights, "
        "texture and a depth ramp up to 48 px, so multires engages) through the Engine API. It fails when "
        "an approximate level falls below its PSNR floor against exact, with the same tonemapped PSNR: "
        + ", ".join("%s >= %g dB" % (q, v) for q, v in TEST_FLOORS.items())
        + ". `reference` must match `exact` to float rounding. multires and preview must give the same bits "
        "for every tile size and thread count. Speed is never asserted.",
        "",
    ]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="a 512x270 frame, diameters 16 and 32, four qualities")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"), help="folder for the CSV, PNG and MD (default docs/)")
    ap.add_argument("--cli", default=os.environ.get("FILMCOMP_CLI") or os.path.join(ROOT, "build", "bin", "filmcomp"),
                    help="the filmcomp binary (default $FILMCOMP_CLI, else build/bin/filmcomp)")
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1, help="worker threads (default: all cores)")
    ap.add_argument("--tile-size", type=int, default=128)
    ap.add_argument("--repeats", type=int, help="timing runs per level, the minimum is kept (default 3, --quick 1)")
    args = ap.parse_args()
    if not os.path.isfile(args.cli):
        sys.exit("no filmcomp CLI at %s (build it, or pass --cli / set FILMCOMP_CLI)" % args.cli)
    cfg = QUICK if args.quick else FULL
    repeats = max(1, args.repeats or cfg["repeats"])
    os.makedirs(args.out, exist_ok=True)
    t0 = time.monotonic()
    load0 = load_average()
    with tempfile.TemporaryDirectory(prefix="accuracy_vs_time-") as work:
        rows = run(cfg, os.path.abspath(args.cli), args.threads, args.tile_size, repeats, work,
                   lambda s: print(s, file=sys.stderr, flush=True))
    elapsed = time.monotonic() - t0
    write_csv(os.path.join(args.out, "accuracy_vs_time.csv"), rows)
    plot(os.path.join(args.out, "accuracy_vs_time.png"), rows)
    write_md(os.path.join(args.out, "accuracy_vs_time.md"), rows, cfg, args.threads, args.tile_size, repeats, elapsed,
             (load0, load_average()), args.quick)
    sys.stderr.flush()
    print("\n".join(table_lines(rows, markdown=False)))
    print("threads %d, tile size %d, min of %d runs, %.1f s" % (args.threads, args.tile_size, repeats, elapsed))


if __name__ == "__main__":
    main()
