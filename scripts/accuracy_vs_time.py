#!/usr/bin/python3
"""What accuracy costs in time: every Defocus quality level on fixed test frames (issue 5).

Renders deterministic test frames through ToFilmSpace -> Defocus -> FromFilmSpace -> Write (EXR,
float, compression none) at every quality level and a few stain sizes, times the Defocus node and
compares each result with `quality: exact`:

  frame           the test frame: `highlights` (generated here with numpy from a fixed seed) or
                  `city` (the examples' plate, from scripts/make_example_plate.py)
  max_diameter    the largest stain diameter in px (the depth -> diameter curve is scaled to it)
  quality         exact | reference | multires | preview, and levels16 / levels32 (= exact with
                  `levels: 16` / `levels: 32` instead of the paper's 256 precomputed stains)
  seconds         CPU seconds of the Defocus node, summed over the threads: the render's process
                  CPU time minus that of the same render without the Defocus node (the node's own
                  clock when that difference is within the spread of the baseline's runs)
  speedup_vs_exact  exact's seconds / this row's seconds
  psnr_db         PSNR against exact on tonemapped RGB, x / (1 + x) per channel (peak 1)
  ssim            SSIM against exact on the same tonemapped RGB (Gaussian window, sigma 1.5,
                  11 taps, K1 0.01, K2 0.03; mean over R, G, B and the pixels whose window fits)
  bokeh_iou       intersection over union of the highlight masks (linear Rec.709 luminance > 1)
                  against exact's, since PSNR hides shape errors
  node_seconds    the Defocus node's "seconds" in --stats (thread time by a steady clock, so it
                  also counts time the threads wait for a core on a busy machine)
  wall_seconds    wall-clock seconds of the whole render (read, film space, defocus, write)
  process_cpu_seconds  user + system CPU seconds of the whole filmcomp process
  runs            timing runs; every time column is the minimum over them
  threads         worker threads (all cores)
  occlusion       Defocus's `occlusion` (false: the paper's model; n/a: the CLI has none)
  note            why a row has no numbers (skipped), or the largest deviation of reference

Writes accuracy_vs_time.csv, .png (speed-up against PSNR, one line per diameter) and .md (the
table, the machine, the date and which level to pick when) into docs/ (or --out DIR), and prints
the table.

    /usr/bin/python3 scripts/accuracy_vs_time.py [--quick] [--out DIR] [--cli PATH] [--threads N] [--repeats N]

--quick runs a small subset (a 512x270 frame, diameters 16 and 32) in a few seconds; the test
tests/scripts/test_accuracy_vs_time.py uses it.
"""

import argparse
import csv
import datetime
import functools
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

from machine_facts import cores, cpu_model

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SEED = 5_2005

# Quality rows: name -> Defocus parameter overrides.
QUALITIES = {
    "exact": {},
    "reference": {"quality": "reference"},
    "multires": {"quality": "multires"},
    "fast": {"quality": "fast"},
    "preview": {"quality": "preview"},
    "levels16": {"levels": 16},
    "levels32": {"levels": 32},
}
# A run is a list of jobs: (frame, occlusion, diameters, qualities). occlusion False is the paper's
# model (all light mixes), which the quality levels approximate; True is Defocus's occlusion layers
# (when the CLI has them), measured on a few rows to show how they change the cost.
# levels16 / levels32 left the full run: fewer levels were never faster and only lost accuracy
# (docs/accuracy_vs_time.md of 2026-12-13); tests/quality/ still holds levels16 to its floor.
FULL = {"width": 2048, "height": 1080, "repeats": 3, "jobs": [
    ("highlights", False, [16, 64, 128], ["exact", "reference", "fast", "multires", "preview"]),
    ("city", False, [16, 64, 128], ["exact", "reference", "fast", "multires", "preview"]),
    ("highlights", True, [64, 128], ["exact", "fast", "multires", "preview"]),
    ("highlights_4k", False, [128], ["exact", "fast", "multires", "preview"]),
]}
QUICK = {"width": 512, "height": 270, "repeats": 1, "jobs": [
    ("highlights", False, [16, 32], ["exact", "multires", "preview", "reference"]),
]}
# A reference render estimated to take longer than this (wall seconds) is skipped.
REFERENCE_BUDGET = 120.0
# Timing runs are repeated until the two fastest agree to this ratio (see run()).
STABLE = 1.10
HIGHLIGHT = 1.0  # linear luminance above which a pixel belongs to a highlight (bokeh) mask
# The PSNR floors tests/quality/test_quality_levels.cpp enforces on its small frames (dB).
TEST_FLOORS = {"multires": 16.5, "preview": 10.5, "levels16": 18.0}

COLUMNS = ["frame", "max_diameter", "quality", "seconds", "speedup_vs_exact", "psnr_db", "ssim", "bokeh_iou",
           "node_seconds", "wall_seconds", "process_cpu_seconds", "runs", "threads", "occlusion", "note"]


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
    "highlights_4k": (lambda: highlight_plate(4096, 2160), depth_curve,
                      "4096x2160, the same kind of plate as `highlights`, generated at that size (about 1600 "
                      "lights), with its curve."),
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
    """Read -> ToFilmSpace -> Defocus (`curve`) -> FromFilmSpace -> Write; without Defocus when
    curve is None (the baseline whose CPU time is subtracted)."""
    with open(path, "w") as f:
        f.write("filmcomp: 1\nnodes:\n")
        f.write("  - {id: plate, type: Read, file: %s}\n" % yaml_value(plate))
        f.write("  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}\n")
        if curve is not None:
            f.write("  - {id: blur, type: Defocus, in: film, curve: {points: %s}, aperture: {blades: 6, rotation: 15, "
                    "roundness: 0.2}}\n" % yaml_value(curve))
        f.write("  - {id: back, type: FromFilmSpace, in: %s}\n" % ("film" if curve is None else "blur"))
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
    return st["nodes"].get("blur", {}).get("seconds", 0.0), wall, cpu


# ---- The run ---------------------------------------------------------------------------------

def machine():
    return cpu_model(platform.processor() or "unknown CPU"), cores()


@functools.lru_cache(maxsize=None)
def revision():
    """The source revision the run measured (git describe; '-dirty' with uncommitted changes).
    Taken when the run starts (main), before the run's own CSV and PNG make the tree dirty."""
    try:
        out = subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"], stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, text=True)
        return out.stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def load_average():
    try:
        return os.getloadavg()[0]
    except OSError:
        return float("nan")


def defocus_params(cli):
    """The Defocus parameter names this CLI knows (from `filmcomp nodes`)."""
    text = subprocess.run([cli, "nodes"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, check=True).stdout
    names, inside = set(), False
    for line in text.splitlines():
        if line and not line[0].isspace():
            inside = line.strip() == "Defocus"
        elif inside and line.startswith("    ") and line.strip():
            names.add(line.split()[0])
    return names


def run(cfg, cli, threads, tile_size, repeats, work, log):
    """Renders every job's (frame, diameter, quality); returns the rows (dicts keyed by COLUMNS)."""
    has_occlusion = "occlusion" in defocus_params(cli)
    rows, plates = [], {}
    baseline = {}  # frame -> process CPU seconds of the same render without Defocus
    for frame, occlusion, diameters, qualities in cfg["jobs"]:
        if occlusion and not has_occlusion:
            log("%s: this CLI's Defocus has no occlusion; those rows are left out" % frame)
            continue
        make, curve, _ = FRAMES[frame]
        if frame not in plates:
            rgb, z = make(cfg["width"], cfg["height"]) if frame == "highlights" else make()
            plates[frame] = os.path.join(work, frame + ".exr")
            write_plate(plates[frame], rgb, z)
        extra = {"occlusion": "true" if occlusion else "false"} if has_occlusion else {}
        occ = extra.get("occlusion", "n/a")
        reference_wall = {}  # diameter -> wall seconds of the reference render
        for d in diameters:
            scene = os.path.join(work, "%s_%d.yaml" % (frame, d))
            write_scene(scene, plates[frame], os.path.join(work, "unused.exr"), curve(d))
            qualities = ["exact"] + [q for q in qualities if q != "exact"]
            here = {q: {"frame": frame, "max_diameter": d, "quality": q, "threads": threads, "occlusion": occ,
                        "note": ""} for q in qualities}
            times = {q: [] for q in qualities}
            params = {q: dict(QUALITIES[q], **extra) for q in qualities}
            tag = "%-10s %-5s %4d" % (frame, occ, d)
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
                        log("%s %-9s %s" % (tag, q, row["note"]))
                        continue
                out = os.path.join(work, "%s_%d_%s.exr" % (frame, d, q))
                times[q].append(render(cli, scene, out, params[q], threads, tile_size))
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
                    worst = float(rel.max())
                    row["note"] = "one run; " + ("the same bits as exact" if worst == 0 else
                                                 "max relative difference to exact %.2g" % worst)
            # More timing runs, interleaved so that other load on the machine hits every level alike,
            # each round with a run of the pass-through baseline. The minimum is the least disturbed
            # run. Then, while the two lowest CPU times of a level differ by more than STABLE, more
            # rounds of those levels (up to 3x the runs). Reference: one run.
            def again(q):
                out = os.path.join(work, "%s_%d_%s.exr" % (frame, d, q))
                times[q].append(render(cli, scene, out, params[q], threads, tile_size))
                os.remove(out)

            def base():
                out = os.path.join(work, "%s_baseline.exr" % frame)
                baseline.setdefault(frame, []).append(render(cli, base_scene, out, {}, threads, tile_size)[2])
                os.remove(out)

            base_scene = os.path.join(work, "%s_baseline.yaml" % frame)
            write_scene(base_scene, plates[frame], os.path.join(work, "unused.exr"), None)
            timed = [q for q in qualities if q != "reference" and times[q]]
            base()
            for _ in range(repeats - 1):
                for q in timed:
                    again(q)
                base()
            cpu_of = lambda q: sorted(t[2] for t in times[q])
            unstable = lambda q: len(times[q]) < 2 or cpu_of(q)[1] > STABLE * cpu_of(q)[0]
            for _ in range(2 * repeats):
                todo = [q for q in timed if unstable(q)]
                if not todo or repeats < 2:
                    break
                for q in todo:
                    again(q)
                base()
            floor = min(baseline[frame])
            noise = max(baseline[frame]) - floor
            for q in qualities:
                if times[q]:
                    node, wall, cpu = (min(t[i] for t in times[q]) for i in range(3))
                    # On a small frame or a busy machine the difference can drown in the baseline's
                    # own spread (even go negative); the node's clock is then the better estimate.
                    seconds = cpu - floor if cpu - floor > noise else node
                    here[q].update(seconds=max(seconds, 1e-3), node_seconds=node, wall_seconds=wall,
                                   process_cpu_seconds=cpu, runs=len(times[q]))
                    log("%s %-9s %7.2f s Defocus CPU (%.2f - %.2f without it), %.2f s node, %.2f s wall; runs: %s"
                        % (tag, q, cpu - floor, cpu, floor, node, wall,
                           " ".join("%.2f/%.2f" % (t[2], t[0]) for t in times[q])))
            for q in qualities:
                if "seconds" in here[q]:
                    here[q]["speedup_vs_exact"] = here["exact"]["seconds"] / here[q]["seconds"]
                rows.append(here[q])
    return rows


def fmt(v, key):
    if v is None or v == "":
        return ""
    if isinstance(v, str):
        return v
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    if key in ("seconds", "node_seconds", "wall_seconds", "process_cpu_seconds"):
        return "%.3f" % v
    if key == "speedup_vs_exact":
        return "%.3g" % v  # never rounds a real ratio to 0.00
    if key == "psnr_db":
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


def groups(rows):
    """(frame, occlusion) in the order of the rows."""
    return list(dict.fromkeys((r["frame"], r["occlusion"]) for r in rows))


def group_name(frame, occlusion):
    return frame + (", occlusion on" if occlusion == "true" else "")


def plot(path, rows):
    """Speed-up against PSNR: a panel per frame, a line per diameter (dotted: occlusion on)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    done = [r for r in rows if "seconds" in r]
    finite = [r["psnr_db"] for r in done if math.isfinite(r["psnr_db"])]
    inf_x = math.ceil((max(finite) if finite else 60.0) / 5.0) * 5.0 + 8.0  # where PSNR inf is drawn
    lo = math.floor((min(finite) if finite else 0) - 2)
    frames = list(dict.fromkeys(r["frame"] for r in done))
    diameters = sorted({r["max_diameter"] for r in done})
    colours = dict(zip(diameters, ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]))
    x_of = lambda r: r["psnr_db"] if math.isfinite(r["psnr_db"]) else inf_x
    speeds = [r["speedup_vs_exact"] for r in done if r["quality"] != "reference"] or [1.0]
    y_lo, y_hi = min(min(speeds), 1.0) / 1.15, max(max(speeds), 1.0) * 1.2
    fig, axes = plt.subplots(1, len(frames), figsize=(7.2 * len(frames), 6.6), dpi=100, sharey=True, squeeze=False)
    for ax, frame in zip(axes[0], frames):
        for occlusion in dict.fromkeys(r["occlusion"] for r in done if r["frame"] == frame):
            layered = occlusion == "true"
            for d in diameters:
                pts = [r for r in done if r["frame"] == frame and r["occlusion"] == occlusion and r["max_diameter"] == d]
                if not pts:
                    continue
                # The line joins the levels one would choose between.
                line = sorted((r for r in pts if r["quality"] != "reference"), key=x_of)
                ax.plot([x_of(r) for r in line], [r["speedup_vs_exact"] for r in line], marker="s" if layered else "o",
                        ls=":" if layered else "-", color=colours[d], alpha=0.65 if layered else 0.95,
                        label="%d px%s" % (d, ", occlusion on" if layered else ""))
                # Points at the same place (exact, and multires below 32 px) share one label; the
                # dotted occlusion lines go unlabelled (the legend tells them apart).
                at = {}
                for r in line:
                    if layered:
                        continue
                    key = (round(x_of(r), 1), round(math.log10(r["speedup_vs_exact"]), 2))
                    at.setdefault(key, []).append(r["quality"])
                for (x, ly), names in at.items():
                    ax.annotate("/".join(names), (x, 10 ** ly), textcoords="offset points", xytext=(4, 4),
                                fontsize=7, color=colours[d])
        # Reference (an oracle with exact's image) is far below the rest: said in words instead.
        refs = [r for r in done if r["frame"] == frame and r["quality"] == "reference"]
        if refs:
            ax.text(0.98, 0.03, "reference (exact's image, off the scale):\n" +
                    ", ".join("%.2fx at %d px" % (r["speedup_vs_exact"], r["max_diameter"]) for r in refs),
                    transform=ax.transAxes, ha="right", va="bottom", fontsize=7.5,
                    bbox=dict(boxstyle="round", fc="white", ec="0.7"))
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(FixedLocator([t for t in (0.5, 0.6, 0.7, 0.8, 0.9, 1, 1.25, 1.5, 1.75, 2, 2.5, 3, 4, 5,
                                                              6, 8, 10) if y_lo <= t <= y_hi]))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: "%gx" % v))
        ax.yaxis.set_minor_locator(NullLocator())
        ax.set_xlim(lo, inf_x + 9)
        ax.set_ylim(y_lo, y_hi)
        ticks = list(range(int(math.ceil(lo / 5.0)) * 5, int(inf_x) - 4, 5))
        ax.set_xticks(ticks + [inf_x])
        ax.set_xticklabels(["%g" % t for t in ticks] + ["inf"])
        ax.axhline(1.0, color="0.6", lw=0.8, zorder=0)
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title("frame: %s" % frame, fontsize=10)
        ax.set_xlabel("PSNR against exact, dB (tonemapped x/(1+x)); inf = identical")
        ax.legend(fontsize=7.5, loc="upper right", title="max stain diameter", title_fontsize=7.5)
    axes[0][0].set_ylabel("speed-up of the Defocus node over exact")
    fig.suptitle("Defocus quality levels: what accuracy costs in time (up and right is better)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _series(rows, group, q, key, unit="", digits=1):
    """'a at 16 px, b at 64 px, ...' for one (frame, occlusion) group and level."""
    out = []
    for r in rows:
        if (r["frame"], r["occlusion"]) == group and r["quality"] == q and "seconds" in r:
            v = r[key]
            text = "inf" if math.isinf(v) else ("%.*f%s" % (digits, v, unit))
            out.append("%s at %d px" % (text, r["max_diameter"]))
    return ", ".join(out)


def measured(rows):
    """Per group, the numbers behind the advice, one line each."""
    out = []
    for g in groups(rows):
        parts = []
        for q, what in (("multires", "multires"), ("preview", "preview"), ("levels16", "levels16"),
                        ("levels32", "levels32"), ("reference", "reference")):
            speed = _series(rows, g, q, "speedup_vs_exact", "x", 2)
            if not speed:
                continue
            text = "%s %s" % (what, speed)
            if q != "reference":
                text += "; PSNR %s" % _series(rows, g, q, "psnr_db", " dB")
            if q in ("multires", "preview"):
                text += "; bokeh IoU %s" % _series(rows, g, q, "bokeh_iou", "", 2)
            parts.append(text)
        out.append("*%s*: %s." % (group_name(*g), ". ".join(parts)))
    # What occlusion layers cost: exact with them over exact without, per frame and diameter.
    for frame, occ in groups(rows):
        if occ != "true":
            continue
        ratios = []
        for r in rows:
            if r["frame"] == frame and r["occlusion"] == "true" and r["quality"] == "exact" and "seconds" in r:
                base = next((b for b in rows if b["frame"] == frame and b["occlusion"] == "false" and
                             b["quality"] == "exact" and b["max_diameter"] == r["max_diameter"] and "seconds" in b), None)
                if base:
                    ratios.append("%.1fx at %d px" % (r["seconds"] / base["seconds"], r["max_diameter"]))
        if ratios:
            out.append("*%s*: exact with occlusion layers takes %s the time of exact without." % (frame, ", ".join(ratios)))
    return out


def pick_advice(rows):
    """The "which level to pick when" bullets, with the measured numbers of the paper-model rows."""
    done = [r for r in rows if "seconds" in r and r["occlusion"] != "true"]
    frames = list(dict.fromkeys(r["frame"] for r in done))
    ds = sorted({r["max_diameter"] for r in done})
    if not done or not ds:
        return []
    small, large = ds[0], ds[-1]

    def get(frame, d, q):
        return next((r for r in done if r["frame"] == frame and r["max_diameter"] == d and r["quality"] == q), None)

    def span(q, key, d, fmt_, reverse=False):
        """The range of `key` over the frames at diameter d, e.g. '1.3x to 1.6x'."""
        vals = [get(f, d, q)[key] for f in frames if get(f, d, q)]
        if not vals:
            return "n/a"
        lo, hi = min(vals), max(vals)
        text = lambda v: "inf" if math.isinf(v) else fmt_ % v
        if text(lo) == text(hi):
            return text(lo)
        # '1.23x to 1.67x' -> '1.23-1.67x', '21.1 dB to 25.6 dB' -> '21.1-25.6 dB'
        a, b = text(lo), text(hi)
        unit = fmt_.replace("%.2f", "").replace("%.1f", "")
        if unit and a.endswith(unit) and b.endswith(unit):
            return "%s-%s" % (a[:-len(unit)], b)
        return "%s-%s" % (a, b)

    x, db, iou = "%.2fx", "%.1f dB", "%.2f"
    out = []
    f0 = frames[0]
    e_small, e_large = get(f0, small, "exact"), get(f0, large, "exact")
    r_small, r_large = get(f0, small, "reference"), get(f0, large, "reference")
    growth = ""
    if e_small and e_large and large > small:
        growth = (" On `%s`, going from %d to %d px stains (%.0fx the area) takes Defocus from %.2f to %.2f s (%.1fx)"
                  % (f0, small, large, (large / small) ** 2, e_small["seconds"], e_large["seconds"],
                     e_large["seconds"] / e_small["seconds"]))
        if r_small and r_large:
            growth += ", and reference from %.2f to %.2f s (%.0fx)" % (
                r_small["seconds"], r_large["seconds"], r_large["seconds"] / r_small["seconds"])
        growth += "."
    out.append("**exact** (the default) for finals. It is the paper's method, and its cost grows with the stain "
               "height, not with the area.%s Part of its cost (finding each source's stain, walking its spans) "
               "does not shrink with the stain size, and that caps what the approximations can gain." % growth)
    if any(get(f, large, "reference") for f in frames):
        same = all("the same bits" in r["note"] for r in done if r["quality"] == "reference")
        out.append("**reference** is a test oracle only. It gives exact's image to float rounding%s at %s the speed "
                   "of exact at %d px." % (" (here the same bits)" if same else "",
                                           span("reference", "speedup_vs_exact", large, x), large))
    if any(get(f, large, "fast") for f in frames):
        out.append("**fast** for large defocus when the result must still look like exact. At %d px it gives a "
                   "speed-up of %s, at %s PSNR and a bokeh IoU of %s; at %d px %s (%s). It scatters the stains "
                   "of dim sources through their outline's edges, a cost per source that does not grow with the "
                   "stain, and keeps exact's spans for highlights (luminance above 1), whose bokeh are what the "
                   "eye sees. What is left is the cost that does not depend on the stain at all (finding each "
                   "source's stain and depth edge, once per tile it reaches), and integrating the outlines' "
                   "buffers once per tile and edge direction: curved blades and circles are flattened to at "
                   "most 4 directions for it. It takes binary, flat stains only: antialias, profile, cats_eye "
                   "and vectors are errors with it."
                   % (large, span("fast", "speedup_vs_exact", large, x), span("fast", "psnr_db", large, db),
                      span("fast", "bokeh_iou", large, iou), small, span("fast", "speedup_vs_exact", small, x),
                      span("fast", "psnr_db", small, db)))
    out.append("**multires** for large defocus, when a few dB may go. At %d px it gives a speed-up of %s, at %s PSNR "
               "and a bokeh IoU of %s. Below 32 px it is exact, bit for bit (PSNR %s at %d px), and any speed "
               "difference there is timing noise. Its coarse bokeh have stair-stepped edges (2 px cells at 1/2, "
               "4 px at 1/4) and grow by up to about a cell, because in film space any bilinear share of a "
               "bright light outweighs the dark around it. So it suits soft or busy backgrounds, temp renders "
               "and large foreground bokeh that nobody inspects edge by edge. It does not suit hero bokeh."
               % (large, span("multires", "speedup_vs_exact", large, x), span("multires", "psnr_db", large, db),
                  span("multires", "bokeh_iou", large, iou), span("multires", "psnr_db", small, db), small))
    best = max((r for r in done if r["max_diameter"] == large and r["quality"] != "exact"),
               key=lambda r: r["speedup_vs_exact"], default=None)
    fastest = " the fastest level," if best and best["quality"] == "preview" else ""
    small_pv = [get(f, small, "preview")["speedup_vs_exact"] for f in frames if get(f, small, "preview")]
    gain = ("saves nothing" if small_pv and max(small_pv) < 1.1 else "saves little") + " (%s at %d px)" % (
        span("preview", "speedup_vs_exact", small, x), small)
    out.append("**preview** for interactive framing and look-development, never for finals. At %d px it is%s "
               "with a speed-up of %s at %s PSNR and IoU %s. With small stains it %s and still costs accuracy "
               "(%s, IoU %s). Its bokeh are visibly blocky at every size."
               % (large, fastest, span("preview", "speedup_vs_exact", large, x), span("preview", "psnr_db", large, db),
                  span("preview", "bokeh_iou", large, iou), gain,
                  span("preview", "psnr_db", small, db), span("preview", "bokeh_iou", small, iou)))
    if any(get(f, large, "levels16") for f in frames):
        out.append("**levels**: keep the paper's 256. Fewer levels are not faster (levels16 %s and levels32 %s at "
                   "%d px), because the stain sizes set the cost, not the number of precomputed stains. They only "
                   "round the sizes more coarsely, and that costs more as the stains grow. levels16 drops from %s "
                   "at %d px to %s at %d px, levels32 from %s to %s."
                   % (span("levels16", "speedup_vs_exact", large, x), span("levels32", "speedup_vs_exact", large, x),
                      large, span("levels16", "psnr_db", small, db), small, span("levels16", "psnr_db", large, db),
                      large, span("levels32", "psnr_db", small, db), span("levels32", "psnr_db", large, db)))
    layered = [r for r in rows if "seconds" in r and r["occlusion"] == "true"]
    if layered:
        ld = sorted({r["max_diameter"] for r in layered})[-1]
        lf = layered[0]["frame"]
        on = next((r for r in layered if r["max_diameter"] == ld and r["quality"] == "exact"), None)
        off = get(lf, ld, "exact")
        lm = next((r for r in layered if r["max_diameter"] == ld and r["quality"] == "multires"), None)
        lp = next((r for r in layered if r["max_diameter"] == ld and r["quality"] == "preview"), None)
        if on and off and lm and lp:
            out.append("**occlusion layers** (`occlusion: true`, Defocus's default) cost exact %.1fx its paper-model "
                       "time on `%s` at %d px. The levels keep their ranking with them: multires %.2fx and preview "
                       "%.2fx, at %.1f and %.1f dB against exact with layers."
                       % (on["seconds"] / off["seconds"], lf, ld, lm["speedup_vs_exact"], lp["speedup_vs_exact"],
                          lm["psnr_db"], lp["psnr_db"]))
    return ["- " + t for t in out]


def write_md(path, rows, cfg, threads, tile_size, repeats, elapsed, loads, quick):
    cpu, cores = machine()
    today = datetime.date.today().isoformat()
    lights = int(round(400 * cfg["width"] * cfg["height"] / (2048 * 1080)))
    lines = [
        "# Defocus: what accuracy costs in time",
        "",
        "Made by `scripts/accuracy_vs_time.py%s` on %s from source revision `%s`: %s, %d cores (`nproc`), "
        "%d threads (all cores), tile size %d. The whole run took %.0f s. The machine was shared: the 1-minute "
        "load average was %.1f at the start and %.1f at the end. So each timing is the minimum of at least %d "
        "interleaved runs, with more runs (up to 3x) until the two fastest agree within %d%%. The `runs` column "
        "gives the count; reference is run once."
        % (" --quick" if quick else "", today, revision(), cpu, cores, threads, tile_size, elapsed, loads[0], loads[1],
           repeats, round((STABLE - 1) * 100)),
        "",
        "Test frames. Each render is Read -> ToFilmSpace (gamma 2.2) -> Defocus (6 blades, rotation 15, "
        "roundness 0.2, binary stains) -> FromFilmSpace -> Write (float EXR, compression none).",
        "",
    ]
    for frame in dict.fromkeys(job[0] for job in cfg["jobs"]):
        desc = FRAMES[frame][2] % {"size": "%dx%d" % (cfg["width"], cfg["height"]), "lights": lights} \
            if frame == "highlights" else FRAMES[frame][2]
        lines.append("- `%s`: %s" % (frame, desc))
    lines += [
        "",
        "Columns:",
        "",
        "- `seconds`: CPU seconds of the Defocus node, summed over the threads. It is the render's process "
        "CPU time (user + system, from `getrusage`) minus that of the same render without the Defocus node "
        "(Read -> ToFilmSpace -> FromFilmSpace -> Write); when that difference is within the spread of the "
        "baseline's own runs, the node's clock (`node_seconds`) is used. `speedup_vs_exact` is exact's seconds "
        "over the row's.",
        "- `node_seconds`: node `blur`'s `seconds` in `--stats`. The engine takes it with a steady clock "
        "around the node's code on each thread, so on a busy machine it also counts the time the threads wait "
        "for a core. On this shared machine it took 0.42 s in one run of this script and 1.16 s in another "
        "(exact at 16 px on `highlights`), while the process CPU time stayed within 4%. That is why the "
        "speed-ups use `seconds`.",
        "- `wall_seconds`: the whole render, reading and writing included. `process_cpu_seconds`: the CPU "
        "time of the whole filmcomp process. `runs`: how many timing runs the minima are taken over.",
        "- `psnr_db`, `ssim`: against `exact`, on tonemapped RGB x/(1+x) (peak 1). SSIM is the Gaussian-"
        "window SSIM of Wang et al. (11 taps, sigma 1.5, K1 0.01, K2 0.03), averaged over R, G and B.",
        "- `bokeh_iou`: the intersection over union of the highlight masks (linear Rec.709 luminance > %g) "
        "against exact's. PSNR hides shape errors; this shows them." % HIGHLIGHT,
        "- `levels16`, `levels32`: exact with `levels: 16` or `levels: 32` instead of the paper's 256 "
        "precomputed stains. `preview` uses 32 levels of its own.",
        "- `reference` is skipped when the estimate from the previous diameter (scaled by the stain area) "
        "exceeds %.0f s wall. The `note` column says so." % REFERENCE_BUDGET,
        "- `occlusion`: Defocus's `occlusion` parameter in the row (`n/a`: the CLI has none).",
        "",
    ]
    paper = [r for r in rows if r["occlusion"] != "true"]
    layered = [r for r in rows if r["occlusion"] == "true"]
    lines += table_lines(paper, markdown=True)
    if layered:
        lines += ["", "### With occlusion layers", "",
                  "Defocus's `occlusion: true` (16 depth layers, each scattered on its own and composited front "
                  "to back) is not the paper's model, so the table above turns it off. These rows measure the levels "
                  "with it on, against exact with it on:", ""]
        lines += table_lines(layered, markdown=True)
    lines += ["", "![speed-up against PSNR](accuracy_vs_time.png)", "", "## Which level to pick when", ""]
    lines += pick_advice(rows) + ["", "The measured numbers, per frame:", ""]
    lines += ["- " + a for a in measured(rows)]
    lines += [
        "",
        "## Error bounds the tests enforce",
        "",
        "`tests/quality/test_quality_levels.cpp` renders small frames of the same kind (256x160, lights, "
        "texture and a depth ramp up to 48 px, so multires engages) through the Engine API. It fails when "
        "an approximate level falls below its PSNR floor against exact, with the same tonemapped PSNR: "
        + ", ".join("%s >= %g dB" % (q, v) for q, v in TEST_FLOORS.items())
        + ". These floors are low because PSNR is harsh on hard-edged bokeh: on those frames a 1 px shift of "
        "the exact image, or stains 5% too large, already measure 20 to 24 dB. So the tests also check "
        "what PSNR barely sees. The bokeh of single lights must stay centred on average over the 4 x 4 "
        "positions on the coarse grid, and within (2^k - 1) / 2 px each. They may grow but never shrink, "
        "by at most 40% in area, with IoU floors 0.84 (multires, 1/2), 0.86 (1/4) and 0.72 (preview at 40 px). "
        "A flat image must stay flat, and energy stains must conserve light at every level. "
        "`reference` must match `exact` to float rounding. multires and preview must give the same bits "
        "for every tile size and thread count, and under translation by a multiple of 4 px. "
        "Speed is never asserted.",
        "",
    ]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main():
    revision()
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
    print("threads %d, tile size %d, at least %d runs each, %.1f s" % (args.threads, args.tile_size, repeats, elapsed))


if __name__ == "__main__":
    main()
