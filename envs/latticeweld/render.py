"""Top-view rendering of a lattice-welding env with pygame (``pip install latticeweld[render]``)."""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

SIZE = 600  # pixels of the longer cell side


class TopViewRenderer:
    """Draws walls, seam, the bead laid so far, body and wheels, slider, torch tip and sensor rays."""

    def __init__(self, mode: str, fps: int = 10):
        try:
            import pygame
        except ImportError as exc:  # pragma: no cover - depends on the install
            raise ImportError(
                "rendering needs pygame; install it with `pip install latticeweld[render]`"
            ) from exc
        self.pygame = pygame
        self.mode = mode
        self.fps = fps
        self.window: Any = None
        self.clock: Any = None
        if mode == "rgb_array":
            os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

    def draw(self, core) -> np.ndarray | None:
        pg = self.pygame
        x_min, x_max, y_min, y_max = core.cell
        scale = SIZE / max(x_max - x_min, y_max - y_min)
        width = int(round((x_max - x_min) * scale))
        height = int(round((y_max - y_min) * scale))
        if self.mode == "human" and self.window is None:
            # Only the display: pg.init() would also open audio (ALSA errors on headless machines).
            pg.display.init()
            self.window = pg.display.set_mode((width, height))
            pg.display.set_caption("latticeweld")
            self.clock = pg.time.Clock()

        def px(p):
            return (int(round((p[0] - x_min) * scale)), int(round((y_max - p[1]) * scale)))

        surf = pg.Surface((width, height))
        surf.fill((245, 245, 240))
        # Walls stand on the boundary; seams are the wall roots.
        pg.draw.rect(surf, (90, 90, 90), pg.Rect(0, 0, width, height), 6)
        path = core.seam_path
        if len(path) >= 2:
            pg.draw.lines(surf, (60, 140, 220), False, [px(p) for p in path], 5)
        bead = core.bead
        if len(bead) >= 2:
            pts = [px(p) for p in bead[:: max(1, len(bead) // 2000)]]
            if len(pts) >= 2:
                pg.draw.lines(surf, (220, 60, 30), False, pts, 4)

        x = core.state
        p = core.params
        phi = x[2]
        h = np.array([math.cos(phi), math.sin(phi)])
        u = np.array([-math.sin(phi), math.cos(phi)])
        p0 = np.array([x[0], x[1]]) - p.d * h
        # Body footprint and wheels at ±b on the axle.
        pg.draw.circle(surf, (180, 190, 200), px(p0), int(p.r_body * scale))
        pg.draw.circle(surf, (70, 80, 90), px(p0), int(p.r_body * scale), 2)
        for side in (-1.0, 1.0):
            c = p0 + side * p.b * u
            a, b = c - p.r_w * h * 1.6, c + p.r_w * h * 1.6
            pg.draw.line(surf, (30, 30, 30), px(a), px(b), max(3, int(0.02 * scale)))
        # Heading arrow.
        pg.draw.line(surf, (30, 30, 30), px(p0), px(p0 + 0.6 * p.r_body * h), 2)
        # Slider and torch tip.
        head = p0 + x[7] * u
        tip = p0 + (x[7] + p.l_torch) * u
        pg.draw.line(surf, (40, 120, 60), px(p0), px(head), 5)
        pg.draw.line(surf, (200, 140, 20), px(head), px(tip), 3)
        pg.draw.circle(surf, (230, 30, 30), px(tip), 5)
        # Sensor rays: rear compensating (along u) and front proximity (along h).
        rear = p0 - p.a * h
        front = p0 + p.a * h
        for origin, direction, reach in ((rear, u, p.l_rear), (front, h, p.l_prox)):
            end = origin + reach * direction
            pg.draw.line(surf, (150, 90, 200), px(origin), px(end), 1)
            pg.draw.circle(surf, (150, 90, 200), px(origin), 3)

        if self.mode == "human":
            self.window.blit(surf, (0, 0))
            pg.event.pump()
            pg.display.flip()
            self.clock.tick(self.fps)
            return None
        return np.ascontiguousarray(np.transpose(pg.surfarray.pixels3d(surf), (1, 0, 2)))

    def close(self):
        if self.window is not None:
            self.pygame.display.quit()
            self.window = None
