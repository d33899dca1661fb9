#!/usr/bin/env python3
"""Draws the art of the bundled cut-out character, Pip (assets/examples/cutout/art/*.png).

Every part is a shape given by a signed distance (negative inside): a rounded rectangle, a
circle, an ellipse or a capsule, filled with a colour and outlined in a darker one, 4 x 4
samples a pixel for anti-aliased edges, written as straight-alpha RGBA8 PNGs with the standard
library only (zlib). Run it from anywhere: `python3 scripts/draw_cutout.py`. The document that
rigs and animates the parts is `cutout_walk()` in plugins/inbetween_format/tests/format/
examples.rs.
"""

import math
import os
import struct
import zlib

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "assets", "examples",
                   "cutout", "art")
SAMPLES = 4
OUTLINE = 2.5


def png(path, width, height, pixels):
    """Writes `pixels` (rows of (r, g, b, a) tuples, top row first) as an RGBA8 PNG."""
    raw = b"".join(b"\x00" + bytes(c for px in row for c in px) for row in pixels)

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    with open(path, "wb") as f:
        f.write(data)


def rounded_rect(cx, cy, hw, hh, r):
    def d(x, y):
        qx = abs(x - cx) - (hw - r)
        qy = abs(y - cy) - (hh - r)
        outside = math.hypot(max(qx, 0.0), max(qy, 0.0))
        return outside + min(max(qx, qy), 0.0) - r
    return d


def circle(cx, cy, r):
    return lambda x, y: math.hypot(x - cx, y - cy) - r


def ellipse(cx, cy, rx, ry):
    # Scaled distance: exact enough for outlines a few pixels wide on these proportions.
    return lambda x, y: (math.hypot((x - cx) / rx, (y - cy) / ry) - 1.0) * min(rx, ry)


def capsule(ax, ay, bx, by, r):
    def d(x, y):
        px, py, vx, vy = x - ax, y - ay, bx - ax, by - ay
        t = max(0.0, min(1.0, (px * vx + py * vy) / (vx * vx + vy * vy)))
        return math.hypot(px - vx * t, py - vy * t) - r
    return d


def draw(name, width, height, layers):
    """Renders `layers` (back to front: (distance, fill, outline or None)) to NAME.png."""
    rows = []
    for y in range(height):
        row = []
        for x in range(width):
            acc = [0.0, 0.0, 0.0, 0.0]  # premultiplied
            for sy in range(SAMPLES):
                for sx in range(SAMPLES):
                    px = x + (sx + 0.5) / SAMPLES
                    py = y + (sy + 0.5) / SAMPLES
                    colour = None
                    for dist, fill, line in layers:
                        d = dist(px, py)
                        if d <= 0.0:
                            colour = line if (line and d > -OUTLINE) else fill
                    if colour:
                        for i in range(3):
                            acc[i] += colour[i]
                        acc[3] += 1.0
            n = SAMPLES * SAMPLES
            a = acc[3] / n
            if a == 0.0:
                row.append((0, 0, 0, 0))
            else:
                row.append(tuple(round(acc[i] / acc[3]) for i in range(3)) + (round(a * 255),))
        rows.append(row)
    png(os.path.join(OUT, name + ".png"), width, height, rows)


SKIN, SKIN_LINE = (242, 204, 166), (140, 90, 60)
HAIR = (96, 62, 34)
SHIRT, SHIRT_LINE = (64, 128, 200), (28, 56, 100)
TROUSERS, TROUSERS_LINE = (70, 70, 84), (30, 30, 38)
SHOE = (36, 32, 30)
DARK = (40, 28, 28)


def main():
    os.makedirs(OUT, exist_ok=True)
    draw("torso", 64, 120, [(rounded_rect(32, 60, 30, 58, 22), SHIRT, SHIRT_LINE)])
    draw("head", 84, 84, [
        (circle(42, 42, 39), SKIN, SKIN_LINE),
        (lambda x, y: max(circle(42, 42, 39)(x, y), y - 30.0), HAIR, None),
        (ellipse(76, 46, 7, 9), SKIN, SKIN_LINE),
    ])
    draw("eye_open", 16, 16, [(circle(8, 8, 7), (255, 255, 255), DARK),
                              (circle(10, 8, 3.2), DARK, None)])
    draw("eye_closed", 16, 16, [(capsule(2.5, 9, 13.5, 9, 1.8), DARK, None)])
    draw("mouth_closed", 24, 12, [(capsule(4, 6, 20, 6, 1.8), (130, 40, 44), None)])
    draw("mouth_open", 24, 12, [(ellipse(12, 6, 10, 5.5), (96, 22, 34), DARK),
                                (ellipse(12, 9, 6, 3), (222, 96, 108), None)])
    draw("upper_arm", 22, 62, [(capsule(11, 11, 11, 51, 10), SHIRT, SHIRT_LINE)])
    draw("forearm", 20, 58, [(capsule(10, 10, 10, 40, 8), SKIN, SKIN_LINE),
                             (circle(10, 47, 9), SKIN, SKIN_LINE)])
    draw("thigh", 26, 70, [(capsule(13, 13, 13, 57, 12), TROUSERS, TROUSERS_LINE)])
    draw("shin", 34, 72, [(capsule(12, 11, 12, 56, 11), TROUSERS, TROUSERS_LINE),
                          (rounded_rect(17, 63, 16, 8, 7), SHOE, None)])


if __name__ == "__main__":
    main()
