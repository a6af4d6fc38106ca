#!/usr/bin/python3
"""Makes examples/plate.exr: a deterministic synthetic night-city plate with a depth channel.

The plate is ray cast from a pinhole camera standing on a city street at night: a graded sky, a
skyline backdrop, building facades along both sides of the street with lit windows and neon signs,
street lamps, cars with head and tail lights, a string of festoon lights close to the camera and a
few mid-grey objects (a checker-faced sign at 9 m to focus on, a car, a utility box, a bollard).
Channels R, G, B (scene-linear, half; point lights are HDR, 5 to 50) and Z (metres along the view
axis, float; 1.5 m for the nearest object, 60 m for the skyline and sky).

Everything comes from a fixed seed, so the file is the same on every run. The file is not
rewritten when it exists and is newer than this script (pass --force to rewrite it anyway).

    /usr/bin/python3 scripts/make_example_plate.py [--out examples/plate.exr] [--width 1280 --height 720]
"""

import argparse
import os
import sys

import numpy as np
import OpenImageIO as oiio

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FAR = 60.0  # depth of the sky and the skyline backdrop, metres
SEED = 20050607


class Plate:
    """A pinhole camera and the frame buffers (colour, depth) it renders into, supersampled."""

    def __init__(self, width, height, ss):
        self.w, self.h, self.ss = width * ss, height * ss, ss
        s = self.w / 1280.0  # every pixel measure below is given for a 1280-wide frame
        self.f = 700.0 * s  # focal length in pixels (about 85 degrees across)
        self.cx, self.cy = self.w / 2.0, 0.56 * self.h  # the horizon sits a little below the middle
        self.cam_y = 1.05  # camera height above the street, metres
        u = (np.arange(self.w) + 0.5 - self.cx) / self.f
        v = (np.arange(self.h) + 0.5 - self.cy) / self.f
        self.dx, self.dy = np.meshgrid(u, -v)  # ray direction (dx, dy, 1): Z of a hit is its t
        self.rgb = np.zeros((self.h, self.w, 3), np.float32)
        self.z = np.full((self.h, self.w), np.inf, np.float32)
        self.lights = 0  # emitters drawn with HDR values (at least 5)

    def project(self, x, y, z):
        """World point -> pixel position (column, row) in the supersampled frame."""
        return self.cx + self.f * x / z, self.cy - self.f * (y - self.cam_y) / z

    def put(self, mask, z, rgb):
        """Depth-tested write: where mask holds and z is nearer than what is there."""
        z = np.broadcast_to(np.asarray(z, np.float32), self.z.shape)
        m = mask & (z < self.z)
        self.z[m] = z[m]
        col = np.broadcast_to(np.asarray(rgb, np.float32), self.rgb.shape)
        self.rgb[m] = col[m]
        return m

    def put_sub(self, sub, mask, z, rgb):
        """put() on the window sub (a pair of slices) of the frame."""
        zs = np.broadcast_to(np.asarray(z, np.float32), mask.shape)
        m = mask & (zs < self.z[sub])
        self.z[sub][m] = zs[m]
        self.rgb[sub][m] = np.broadcast_to(np.asarray(rgb, np.float32), mask.shape + (3,))[m]

    def disc(self, x, y, z, radius_m, rgb, min_px=0.75, aspect=1.0):
        """A small emitter (lamp, headlight, bulb): a disc at least min_px (final pixels) wide."""
        px, py = self.project(x, y, z)
        r = max(radius_m * self.f / z, min_px * self.ss)
        x0, x1 = int(max(px - r - 1, 0)), int(min(px + r + 2, self.w))
        y0, y1 = int(max(py - r * aspect - 1, 0)), int(min(py + r * aspect + 2, self.h))
        if x0 >= x1 or y0 >= y1:
            return
        yy, xx = np.mgrid[y0:y1, x0:x1] + 0.5
        inside = ((xx - px) / r) ** 2 + ((yy - py) / (r * aspect)) ** 2 <= 1.0
        sub = (slice(y0, y1), slice(x0, x1))
        m = inside & (z < self.z[sub])
        self.lights += int(max(rgb) >= 5 and m.any())
        self.z[sub][m] = z
        self.rgb[sub][m] = rgb

    def glow(self, x, y, z, rgb, sigma_px):
        """A faint halation halo around a light (added light; depth unchanged)."""
        px, py = self.project(x, y, z)
        s = sigma_px * self.ss
        x0, x1 = int(max(px - 4 * s, 0)), int(min(px + 4 * s + 1, self.w))
        y0, y1 = int(max(py - 4 * s, 0)), int(min(py + 4 * s + 1, self.h))
        if x0 >= x1 or y0 >= y1:
            return
        yy, xx = np.mgrid[y0:y1, x0:x1] + 0.5
        g = np.exp(-((xx - px) ** 2 + (yy - py) ** 2) / (2 * s * s))
        sub = (slice(y0, y1), slice(x0, x1))
        visible = self.z[sub] >= z * 0.98  # not in front of something nearer
        self.rgb[sub] += (g * visible)[..., None] * np.asarray(rgb, np.float32)

    def finish(self):
        """Box-filters the colour; depth keeps the nearest sample of each pixel (no mixed depths)."""
        ss, h, w = self.ss, self.h // self.ss, self.w // self.ss
        rgb = self.rgb.reshape(h, ss, w, ss, 3).mean(axis=(1, 3))
        z = self.z.reshape(h, ss, w, ss).min(axis=(1, 3))
        return rgb.astype(np.float32), np.minimum(z, FAR).astype(np.float32)


def lamp_light(px, py, pz, lamps, ambient):
    """Light arriving at world points from the street lamps: falloff pools plus an ambient term."""
    px, py, pz = np.broadcast_arrays(px, py, pz)
    light = np.zeros(px.shape + (3,), np.float32) + np.asarray(ambient, np.float32)
    for (lx, ly, lz, col, power) in lamps:
        d2 = (px - lx) ** 2 + (py - ly) ** 2 + (pz - lz) ** 2
        light += (power / (1.0 + d2 * 0.35))[..., None] * np.asarray(col, np.float32)
    return light


def make_plate(width, height, ss=2):
    rng = np.random.default_rng(SEED)
    P = Plate(width, height, ss)
    H, W = P.h, P.w
    sodium = (1.0, 0.52, 0.18)
    led = (0.85, 0.92, 1.0)

    # ---- Street lamps (they also light the street and the facades) ---------------------------
    lamps = []  # (x, y, z, colour, power) of the lamp heads
    for side, x_pole in ((-1, -5.4), (1, 5.4)):
        for i, z in enumerate(np.arange(7.0 if side < 0 else 13.0, 62.0, 12.5)):
            col = sodium if (i + (side > 0)) % 3 else led
            lamps.append((x_pole - side * 0.9, 6.2, float(z), col, 0.09))

    # ---- Sky: deep blue at the top, a warm light-pollution glow on the horizon ---------------
    v = np.linspace(0.0, 1.0, H)[:, None]  # 0 top, 1 bottom
    horizon = P.cy / H
    t = np.clip(v / horizon, 0, 1)
    top, low = np.array([0.004, 0.006, 0.018]), np.array([0.055, 0.035, 0.030])
    sky = top + (low - top) * (t ** 3)[..., None]
    sky = np.broadcast_to(sky, (H, W, 3)).astype(np.float32)
    sky = sky * (1 + 0.04 * rng.standard_normal((H, W, 1))).astype(np.float32)
    P.rgb[:] = sky
    P.z[:] = FAR

    # ---- Skyline backdrop at 44-58 m: towers with small lit windows --------------------------
    x = 0
    while x < W:
        bw = int(rng.uniform(40, 130) * W / 1280)
        bz = float(rng.uniform(44, 58))
        top_m = float(rng.uniform(8, 42)) * (1.5 if rng.random() < 0.12 else 1.0)
        _, top_row = P.project(0, top_m, bz)
        top_row = int(max(top_row, 0))
        x1 = min(x + bw, W)
        base = np.array([0.012, 0.013, 0.019]) * rng.uniform(0.6, 1.5)
        sub = (slice(top_row, H), slice(x, x1))
        gy, gx = np.mgrid[top_row:H, x:x1]
        col = np.empty(gy.shape + (3,), np.float32)
        col[:] = base
        # windows: 2x2 px on a 4x5 px grid (final pixels), some of them lit, whole floors dark
        cw, ch = 4 * ss, 5 * ss
        cell = ((gy - top_row) % ch < 2 * ss) & ((gx - x) % cw < 2 * ss) & (gy > top_row + 3 * ss)
        p_lit = rng.uniform(0.04, 0.13)
        lit_cells = rng.random(((H - top_row) // ch + 2, bw // cw + 2)) < p_lit
        floor_on = rng.random((H - top_row) // ch + 2) < 0.8
        iy, ix = (gy - top_row) // ch, (gx - x) // cw
        lit = cell & lit_cells[iy, ix] & floor_on[iy]
        tone = rng.uniform(0.06, 0.45, lit_cells.shape)[iy, ix]
        warm = np.where(rng.random(lit_cells.shape)[iy, ix][..., None] < 0.75, [1.0, 0.72, 0.38], [0.7, 0.85, 1.0])
        col[lit] = (warm * tone[..., None])[lit]
        col[cell & ~lit] = base * 0.6
        m = bz < P.z[sub]
        P.z[sub][m] = bz
        P.rgb[sub][m] = col[m]
        # an aircraft-warning light on the tall ones
        if top_m > 35:
            lx = (x + bw / 2 - P.cx) * bz / P.f
            P.disc(lx, top_m + 0.5, bz - 0.5, 0.2, (30.0, 1.2, 0.6))
        x += bw - int(rng.uniform(0, 12) * W / 1280)
    # a few distant bright lights scattered across the skyline (floodlit roofs, beacons)
    for _ in range(14):
        lz = float(rng.uniform(45, 57))
        px = rng.uniform(0.02, 0.98) * W
        py = rng.uniform(0.25, 0.52) * H
        if P.z[int(py), int(px)] < FAR:  # only on a building
            lx, ly = (px - P.cx) * lz / P.f, P.cam_y - (py - P.cy) * lz / P.f
            c = [(1.0, 0.8, 0.5), (0.7, 0.85, 1.0), (1.0, 0.4, 0.15)][int(rng.integers(3))]
            P.disc(lx, ly, lz - 0.5, 0.15, tuple(np.array(c) * rng.uniform(5, 14)))

    # ---- The street: asphalt with lane markings, pavements, lamp light pools -----------------
    road_half, walk = 4.6, 7.5
    v0 = int(P.cy) + 1
    sub = (slice(v0, H), slice(0, W))
    dx, dy = P.dx[sub], P.dy[sub]
    zg = P.cam_y / np.maximum(-dy, 1e-6)
    xg = dx * zg
    asphalt = 0.022 * (1 + 0.25 * rng.standard_normal(zg.shape))
    paving = 0.045 * (1 + 0.15 * rng.standard_normal(zg.shape))
    tiles = ((np.floor(xg / 0.6) + np.floor(zg / 0.6)) % 2) * 0.008
    albedo = np.where(np.abs(xg) < road_half, asphalt, paving + tiles)
    dashes = (np.abs(xg) < 0.07) & ((zg % 7.0) < 3.5)
    edges = np.abs(np.abs(xg) - (road_half - 0.25)) < 0.06
    curb = np.abs(np.abs(xg) - road_half) < 0.12
    albedo = np.where(dashes | edges, 0.30, albedo)
    albedo = np.where(curb, 0.07, albedo)
    ground = albedo[..., None] * lamp_light(xg, 0 * xg, zg, lamps, (0.30, 0.33, 0.45))
    # a wet road: short dim streaks below the lamps' mirror images
    rows = np.arange(v0, H)[:, None]
    for (lx, ly, lz, col, power) in lamps:
        px, py = P.project(lx, -ly, lz)
        streak = np.exp(-((np.arange(W)[None, :] - px) / (2.5 * ss)) ** 2) * np.exp(-np.abs(rows - py) / (18 * ss))
        ground += (0.08 * streak * (np.abs(xg) < road_half))[..., None] * np.asarray(col, np.float32)
    P.put_sub(sub, np.abs(xg) < walk + 3, zg, ground)

    # ---- Facades on both sides: buildings of different heights with windows and shops --------
    neon = [(1.0, 0.1, 0.7), (0.1, 0.9, 1.0), (0.2, 1.0, 0.3), (1.0, 0.25, 0.05), (0.45, 0.3, 1.0), (1.0, 0.9, 0.2)]
    for side, xf in ((-1, -walk), (1, walk)):
        zpos, segs = 2.0, []
        while zpos < FAR:
            length = float(rng.uniform(7, 16))
            segs.append((zpos, min(zpos + length, FAR), float(rng.uniform(7, 26)),
                         np.array([0.028, 0.024, 0.022]) * rng.uniform(0.6, 1.5), rng.uniform(0.2, 0.45)))
            zpos += length
        for (z0, z1, bh, base, lit_p) in segs:
            ua, ub = sorted((P.cx + P.f * xf / z0, P.cx + P.f * xf / z1))
            ua, ub = int(max(ua - 1, 0)), int(min(ub + 2, W))
            if ua >= ub:
                continue
            sub = (slice(0, H), slice(ua, ub))
            dx, dy = P.dx[sub], P.dy[sub]
            ok = dx * side > 1e-6
            zf = xf / np.where(ok, dx, side)
            yf = P.cam_y + dy * zf
            m = ok & (zf >= z0) & (zf < z1) & (yf >= 0) & (yf < bh)
            col = base[None, None, :] * lamp_light(xf + 0 * zf, yf, zf, lamps, (0.35, 0.38, 0.5))
            # windows on the upper floors: 1.2 x 1.5 m every 2.4 m, floors every 3.2 m
            fz, fy = (zf - z0) % 2.4, (yf - 4.0) % 3.2
            win = (fz > 0.6) & (fz < 1.8) & (fy > 0.9) & (fy < 2.4) & (yf > 4.0) & (yf < bh - 1.0)
            key = np.floor((zf - z0) / 2.4) * 131 + np.floor((yf - 4.0) / 3.2) * 17 + int(z0 * 7)
            hsh = np.sin(key * 12.9898 + side * 78.233) * 43758.5453
            hsh = hsh - np.floor(hsh)
            lit = win & (hsh < lit_p)
            tint = np.where((hsh * 7 % 1.0)[..., None] < 0.7, [1.0, 0.66, 0.32], [0.7, 0.82, 1.0])
            # lit rooms are brighter towards the top of the window (a ceiling lamp), curtains vary
            glow = (0.12 + 0.45 * (hsh * 13 % 1.0)) * (0.7 + 0.5 * np.clip((fy - 0.9) / 1.5, 0, 1))
            col = np.where(win[..., None], 0.010, col)
            col = np.where(lit[..., None], tint * glow[..., None], col)
            # a shop window on the ground floor
            shop = (yf > 0.4) & (yf < 2.7) & ((zf - z0) > 1.0) & ((zf - z0) < (z1 - z0) - 1.0)
            if rng.random() < 0.7:
                # lit from inside: brighter at the top, dark mullions every 1.6 m, a darker sill
                shop_col = np.array([1.0, 0.80, 0.52]) * rng.uniform(0.15, 0.5)
                bright = (0.35 + 0.65 * np.clip((yf - 0.4) / 2.3, 0, 1) ** 2) * (1 + 0.4 * np.sin(zf * 2.1))
                mull = ((zf - z0) % 1.6 < 0.12) | (yf < 0.9)
                shop_px = np.where(mull[..., None], 0.006, shop_col * bright[..., None])
                col = np.where(shop[..., None], shop_px, col)
            P.put_sub(sub, m, zf, col)
            # a neon blade sign above some shops: a vertical row of bright tubes sticking out
            if rng.random() < 0.8 and z0 > 5:
                nz = float(z0 + rng.uniform(1.0, max((z1 - z0) - 1.0, 1.5)))
                c = np.array(neon[int(rng.integers(len(neon)))]) * rng.uniform(6, 18)
                for k in range(int(rng.integers(3, 7))):
                    for out in (0.25, 0.55):
                        P.disc(xf - side * out, 3.3 + 0.42 * k, nz, 0.07, tuple(c))
                    P.glow(xf - side * 0.4, 3.3 + 0.42 * k, nz, tuple(c * 0.003), 4)

    gy_all, gx_all = np.mgrid[0:H, 0:W] + 0.5

    def box(x0, y0, x1, y1, z, rgb):
        """A camera-facing rectangle in world units at depth z."""
        (a0, b0), (a1, b1) = P.project(x0, y1, z), P.project(x1, y0, z)
        sub = (slice(int(max(b0, 0)), int(min(b1 + 1, H))), slice(int(max(a0, 0)), int(min(a1 + 1, W))))
        gx, gy = gx_all[sub], gy_all[sub]
        if gx.size:
            P.put_sub(sub, (gx > a0) & (gx < a1) & (gy > b0) & (gy < b1), z, rgb)
        return sub

    # ---- Lamp posts and heads ----------------------------------------------------------------
    pole_col = (0.008, 0.008, 0.009)
    for (lx, ly, lz, col, power) in lamps:
        side = -1 if lx < 0 else 1
        pole_x = lx + side * 0.9
        box(pole_x - 0.07, 0, pole_x + 0.07, ly + 0.25, lz, pole_col)
        box(min(pole_x, lx), ly + 0.1, max(pole_x, lx), ly + 0.25, lz, pole_col)
        k = 40.0 if col == led else 24.0
        P.disc(lx, ly, lz - 0.1, 0.16, tuple(np.array(col) * k), aspect=0.6)
        P.glow(lx, ly, lz - 0.1, tuple(np.array(col) * 0.012), 6)

    # ---- Traffic lights ----------------------------------------------------------------------
    for (tx, tz, c, hy) in ((-4.9, 22.0, (0.1, 1.0, 0.35), 3.05), (4.9, 22.5, (1.0, 0.06, 0.02), 3.55),
                            (-4.9, 40.0, (1.0, 0.5, 0.0), 3.3)):
        box(tx - 0.06, 0, tx + 0.06, 3.2, tz, (0.01, 0.01, 0.01))
        box(tx - 0.18, 2.75, tx + 0.18, 3.85, tz - 0.05, (0.006, 0.006, 0.006))
        P.disc(tx, hy, tz - 0.15, 0.1, tuple(np.array(c) * 18))
        P.glow(tx, hy, tz - 0.15, tuple(np.array(c) * 0.01), 4)

    # ---- Cars: oncoming (headlights) on the left, going away (tail lights) on the right ------
    def car(x, z, body, front, lights_col, lights_k):
        w = 1.8
        shade = lamp_light(np.array(x), np.array(0.9), np.array(z), lamps, (0.3, 0.33, 0.45))
        body = np.asarray(body) * shade
        box(x - w / 2, 0.22, x + w / 2, 1.0, z, body)  # body
        box(x - w / 2 + 0.1, 0.15, x - w / 2 + 0.45, 0.35, z - 0.02, (0.004,) * 3)  # tyres
        box(x + w / 2 - 0.45, 0.15, x + w / 2 - 0.1, 0.35, z - 0.02, (0.004,) * 3)
        box(x - w * 0.4, 1.0, x + w * 0.4, 1.42, z + 0.3, body * 0.9)  # roof
        box(x - w * 0.36, 1.03, x + w * 0.36, 1.36, z + 0.25, body * 0.25 + 0.004)  # rear/front window
        if not front:
            box(x - 0.26, 0.42, x + 0.26, 0.55, z - 0.02, (0.25, 0.25, 0.22))  # number plate
        for dxl in (-0.68, 0.68):
            P.disc(x + dxl, 0.75, z - 0.05, 0.11 if front else 0.09, tuple(np.array(lights_col) * lights_k),
                   aspect=0.7 if front else 0.6)
            P.glow(x + dxl, 0.75, z - 0.05, tuple(np.array(lights_col) * (0.02 if front else 0.01)), 4)

    for z in (55.0, 41.0, 27.0, 14.0):
        car(-2.3, z, (0.05, 0.05, 0.06), True, (0.95, 0.97, 1.0), 45)
    for z, body in ((49.0, (0.09, 0.09, 0.09)), (33.0, (0.04, 0.05, 0.08)), (19.0, (0.12, 0.02, 0.02))):
        car(2.3, z, body, False, (1.0, 0.015, 0.01), 14)
    # a mid-grey car close to the camera pulling away on the right (big tail lights)
    car(2.2, 6.5, (0.18, 0.18, 0.18), False, (1.0, 0.015, 0.01), 16)

    # ---- Mid-grey objects --------------------------------------------------------------------
    # the focus target: a checker-faced sign on a post on the left pavement, 9 m away
    sz, sx = 9.0, -3.2
    box(sx - 0.04, 0, sx + 0.04, 1.5, sz, (0.05, 0.05, 0.05))
    sub = box(sx - 0.55, 1.5, sx + 0.55, 2.9, sz, (0, 0, 0))
    wx, wy = (gx_all[sub] - P.cx) * sz / P.f, P.cam_y - (gy_all[sub] - P.cy) * sz / P.f
    checker = ((np.floor((wx - sx) / 0.1375) + np.floor((wy - 1.5) / 0.1375)) % 2).astype(np.float32)
    lit = lamp_light(np.array(sx), np.array(2.2), np.array(sz), lamps, (0.5, 0.52, 0.6))
    P.rgb[sub] = np.where((P.z[sub] == sz)[..., None], (0.06 + 0.30 * checker)[..., None] * lit, P.rgb[sub])
    # a grey utility box on the right pavement, 24 m away
    lit = lamp_light(np.array(6.0), np.array(0.8), np.array(24.0), lamps, (0.5, 0.52, 0.6))
    box(5.6, 0.0, 6.5, 1.3, 24.0, 0.18 * lit)
    # a grey sphere on a bollard at 1.5 m, bottom left (the nearest thing)
    bx, bz, br = -0.62, 1.5, 0.13
    cxp, cyp = P.project(bx, 0.78, bz)
    rp = br * P.f / bz
    post = (np.abs(gx_all - cxp) < 0.05 * P.f / bz) & (gy_all > cyp)
    P.put(post, bz + 0.02, 0.18 * np.array([0.10, 0.09, 0.09]))
    d2 = ((gx_all - cxp) ** 2 + (gy_all - cyp) ** 2) / rp ** 2
    sphere = d2 <= 1
    nz = np.sqrt(np.clip(1 - d2, 0, 1))
    nx, ny = (gx_all - cxp) / rp, -(gy_all - cyp) / rp
    shade = 0.02 + 0.35 * np.clip(0.55 * nx + 0.6 * ny + 0.55 * nz, 0, 1) ** 1.2  # lamp up-right
    P.put(sphere, bz - br * nz, 0.18 * shade[..., None] * np.array([1.0, 0.8, 0.6]))

    # ---- Festoon lights strung across the street near the camera (foreground bokeh) ----------
    z0, z1, n, sag = 2.6, 3.6, 13, 0.35
    for i in range(n):
        t = i / (n - 1)
        c = np.array([1.0, 0.78, 0.45]) * rng.uniform(6, 12)
        P.disc(-2.2 + 4.6 * t, 2.55 - sag * 4 * t * (1 - t), z0 + (z1 - z0) * t, 0.025, tuple(c))
    for tw in np.linspace(-0.05, 1.1, 500):  # the wire
        P.disc(-2.2 + 4.6 * tw, 2.55 - sag * 4 * tw * (1 - tw) + 0.035, z0 + (z1 - z0) * tw, 0.004,
               (0.004, 0.004, 0.004), min_px=0.5)

    rgb, z = P.finish()
    return rgb, z, P.lights


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "examples", "plate.exr"))
    ap.add_argument("--width", type=int, default=1280)
    ap.add_argument("--height", type=int, default=720)
    ap.add_argument("--force", action="store_true", help="rewrite the plate even if it is up to date")
    args = ap.parse_args()
    out = os.path.abspath(args.out)
    if not args.force and os.path.exists(out) and os.path.getmtime(out) >= os.path.getmtime(__file__):
        spec = oiio.ImageInput.open(out)
        if spec is not None:
            same = spec.spec().width == args.width and spec.spec().height == args.height
            spec.close()
            if same:
                print(out)
                return 0
    rgb, z, lights = make_plate(args.width, args.height)
    pixels = np.concatenate([rgb, z[..., None]], axis=2)
    spec = oiio.ImageSpec(args.width, args.height, 4, oiio.HALF)
    spec.channelnames = ("R", "G", "B", "Z")
    spec.channelformats = (oiio.HALF, oiio.HALF, oiio.HALF, oiio.FLOAT)
    spec.attribute("compression", "zip")
    spec.attribute("Software", "filmcomp scripts/make_example_plate.py")
    spec.attribute("ImageDescription", "synthetic night-city plate; Z = depth in metres")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    tmp = out + ".tmp.exr"
    o = oiio.ImageOutput.create(tmp)
    if o is None or not o.open(tmp, spec) or not o.write_image(pixels):
        sys.exit("cannot write %s: %s" % (out, oiio.geterror()))
    o.close()
    os.replace(tmp, out)
    print("%s (%d point lights, depth %.1f to %.1f m)" % (out, lights, z.min(), z.max()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
