"""Top-view rendering of a lattice-welding env. ``rgb_array`` frames are drawn with numpy
alone (the base install); the ``human`` window needs pygame (``pip install latticeweld[render]``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

SIZE = 600  # pixels of the longer cell side

Color = tuple[int, int, int]


class Canvas:
    """An RGB image with the few anti-alias-free primitives the top view needs."""

    def __init__(self, width: int, height: int, background: Color):
        self.image = np.empty((height, width, 3), np.uint8)
        self.image[:] = background

    def _region(self, lo: np.ndarray, hi: np.ndarray):
        h, w = self.image.shape[:2]
        x0, y0 = max(int(math.floor(lo[0])), 0), max(int(math.floor(lo[1])), 0)
        x1, y1 = min(int(math.ceil(hi[0])) + 1, w), min(int(math.ceil(hi[1])) + 1, h)
        if x0 >= x1 or y0 >= y1:
            return None
        ys, xs = np.mgrid[y0:y1, x0:x1]
        return (slice(y0, y1), slice(x0, x1)), xs.astype(np.float64), ys.astype(np.float64)

    def line(self, a, b, color: Color, width: int = 1) -> None:
        self.lines([a, b], color, width)

    def lines(self, points, color: Color, width: int = 1) -> None:
        """A polyline: a disk of the width stamped every half pixel along it (vectorised)."""
        pts = np.asarray(points, np.float64)
        seg = np.diff(pts, axis=0)
        steps = np.maximum(np.ceil(2.0 * np.hypot(seg[:, 0], seg[:, 1])).astype(int), 1)
        start = np.repeat(pts[:-1], steps, axis=0)
        frac = np.concatenate([np.arange(k) / k for k in steps])[:, None]
        samples = np.vstack([start + frac * np.repeat(seg, steps, axis=0), pts[-1:]])
        r = max(width, 1) / 2.0
        k = int(math.ceil(r))
        oy, ox = np.mgrid[-k : k + 1, -k : k + 1]
        disk = (ox**2 + oy**2) <= r * r
        offsets = np.stack([ox[disk], oy[disk]], axis=1)
        xy = np.rint(samples)[:, None, :].astype(int) + offsets[None]
        xy = xy.reshape(-1, 2)
        h, w = self.image.shape[:2]
        ok = (xy[:, 0] >= 0) & (xy[:, 0] < w) & (xy[:, 1] >= 0) & (xy[:, 1] < h)
        self.image[xy[ok, 1], xy[ok, 0]] = color

    def circle(self, c, radius: float, color: Color, width: int = 0) -> None:
        c = np.asarray(c, np.float64)
        region = self._region(c - radius, c + radius)
        if region is None:
            return
        (sl, xs, ys) = region
        dist = np.hypot(xs - c[0], ys - c[1])
        inside = dist <= radius if width == 0 else (dist <= radius) & (dist > radius - width)
        self.image[sl][inside] = color

    def frame(self, color: Color, width: int) -> None:
        self.image[:width], self.image[-width:] = color, color
        self.image[:, :width], self.image[:, -width:] = color, color


class TopViewRenderer:
    """Draws walls, seam, the bead laid so far, body and wheels, slider, torch tip and sensor rays."""

    def __init__(self, mode: str, fps: int = 10):
        self.pygame: Any = None
        if mode == "human":
            try:
                import pygame
            except ImportError as exc:  # pragma: no cover - depends on the install
                raise ImportError(
                    "render_mode='human' opens a window with pygame; install it with "
                    "`pip install latticeweld[render]` (render_mode='rgb_array' needs nothing extra)"
                ) from exc
            self.pygame = pygame
        self.mode = mode
        self.fps = fps
        self.window: Any = None
        self.clock: Any = None

    def draw(self, core) -> np.ndarray | None:
        x_min, x_max, y_min, y_max = core.cell
        scale = SIZE / max(x_max - x_min, y_max - y_min)
        width = int(round((x_max - x_min) * scale))
        height = int(round((y_max - y_min) * scale))

        def px(p):
            return (int(round((p[0] - x_min) * scale)), int(round((y_max - p[1]) * scale)))

        surf = Canvas(width, height, (245, 245, 240))
        # Walls stand on the boundary; seams are the wall roots.
        surf.frame((90, 90, 90), 6)
        path = core.seam_path
        if len(path) >= 2:
            surf.lines([px(p) for p in path], (60, 140, 220), 5)
        bead = core.bead
        if len(bead) >= 2:
            pts = [px(p) for p in bead[:: max(1, len(bead) // 2000)]]
            if len(pts) >= 2:
                surf.lines(pts, (220, 60, 30), 4)

        x = core.state
        p = core.params
        phi = x[2]
        h = np.array([math.cos(phi), math.sin(phi)])
        u = np.array([-math.sin(phi), math.cos(phi)])
        p0 = np.array([x[0], x[1]]) - p.d * h
        # Body footprint and wheels at ±b on the axle.
        surf.circle(px(p0), int(p.r_body * scale), (180, 190, 200))
        surf.circle(px(p0), int(p.r_body * scale), (70, 80, 90), 2)
        for side in (-1.0, 1.0):
            c = p0 + side * p.b * u
            a, b = c - p.r_w * h * 1.6, c + p.r_w * h * 1.6
            surf.line(px(a), px(b), (30, 30, 30), max(3, int(0.02 * scale)))
        # Heading arrow.
        surf.line(px(p0), px(p0 + 0.6 * p.r_body * h), (30, 30, 30), 2)
        # Slider and torch tip.
        head = p0 + x[7] * u
        tip = p0 + (x[7] + p.l_torch) * u
        surf.line(px(p0), px(head), (40, 120, 60), 5)
        surf.line(px(head), px(tip), (200, 140, 20), 3)
        surf.circle(px(tip), 5, (230, 30, 30))
        # Sensor rays: rear compensating (along u) and front proximity (along h).
        rear = p0 - p.a * h
        front = p0 + p.a * h
        for origin, direction, reach in ((rear, u, p.l_rear), (front, h, p.l_prox)):
            end = origin + reach * direction
            surf.line(px(origin), px(end), (150, 90, 200), 1)
            surf.circle(px(origin), 3, (150, 90, 200))

        if self.mode == "human":
            self._show(surf.image)
            return None
        return surf.image

    def _show(self, image: np.ndarray) -> None:
        pg = self.pygame
        if self.window is None:
            # Only the display: pg.init() would also open audio (ALSA errors on headless machines).
            pg.display.init()
            self.window = pg.display.set_mode((image.shape[1], image.shape[0]))
            pg.display.set_caption("latticeweld")
            self.clock = pg.time.Clock()
        self.window.blit(pg.surfarray.make_surface(np.transpose(image, (1, 0, 2))), (0, 0))
        pg.event.pump()
        pg.display.flip()
        self.clock.tick(self.fps)

    def close(self):
        if self.window is not None:
            self.pygame.display.quit()
            self.window = None
