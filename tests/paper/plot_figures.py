#!/usr/bin/python3
"""Draws vigil-paper's figures (DIR/fig*.csv) as SVG files beside them (DIR/fig*.svg).

Standard library only: a small line / stacked-bar chart writer, enough for the paper's Figs. 4,
6, 7, 8 and 9. A missing CSV is skipped (vigil-paper --figures may have made only some).
Usage: plot_figures.py DIR
"""
import csv
import math
import os
import sys
from xml.sax.saxutils import escape

W, H = 720, 420
LEFT, RIGHT, TOP, BOTTOM = 70, 190, 40, 55
COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f"]


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(x):
    v = float(x)
    return v if math.isfinite(v) else None


def nice_max(v):
    if v <= 0:
        return 1.0
    e = 10 ** math.floor(math.log10(v))
    for m in (1, 2, 2.5, 5, 10):
        if m * e >= v:
            return m * e
    return 10 * e


class Chart:
    """One SVG chart: axes with ticks, a title, a legend on the right."""

    def __init__(self, title, xlabel, ylabel, xmin, xmax, ymax):
        self.xmin, self.xmax = xmin, xmax if xmax > xmin else xmin + 1
        self.ymax = nice_max(ymax)
        self.parts = []
        self.legend = []
        pw, ph = W - LEFT - RIGHT, H - TOP - BOTTOM
        self.pw, self.ph = pw, ph
        p = self.parts
        p.append(f'<text x="{W / 2}" y="22" text-anchor="middle" font-size="15">'
                 f'{escape(title)}</text>')
        p.append(f'<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" '
                 f'stroke="#333"/>')
        for i in range(6):
            yv = self.ymax * i / 5
            y = self.y(yv)
            p.append(f'<line x1="{LEFT}" y1="{y:.1f}" x2="{LEFT + pw}" y2="{y:.1f}" '
                     f'stroke="#ddd"/>')
            p.append(f'<text x="{LEFT - 6}" y="{y + 4:.1f}" text-anchor="end" '
                     f'font-size="11">{yv:g}</text>')
        p.append(f'<text x="{LEFT + pw / 2}" y="{H - 12}" text-anchor="middle" '
                 f'font-size="12">{escape(xlabel)}</text>')
        p.append(f'<text x="16" y="{TOP + ph / 2}" text-anchor="middle" font-size="12" '
                 f'transform="rotate(-90 16 {TOP + ph / 2})">{escape(ylabel)}</text>')

    def x(self, v):
        return LEFT + (v - self.xmin) / (self.xmax - self.xmin) * self.pw

    def y(self, v):
        return TOP + self.ph - min(v, self.ymax) / self.ymax * self.ph

    def xticks(self, ticks, labels=None):
        for i, t in enumerate(ticks):
            lab = labels[i] if labels else f"{t:g}"
            self.parts.append(f'<text x="{self.x(t):.1f}" y="{TOP + self.ph + 16}" '
                              f'text-anchor="middle" font-size="11">{escape(str(lab))}</text>')

    def line(self, xs, ys, name, colour, dash=False):
        pts = [(self.x(a), self.y(b)) for a, b in zip(xs, ys) if b is not None]
        if pts:
            d = " ".join(f"{a:.1f},{b:.1f}" for a, b in pts)
            extra = ' stroke-dasharray="5,3"' if dash else ""
            self.parts.append(f'<polyline points="{d}" fill="none" stroke="{colour}" '
                              f'stroke-width="1.8"{extra}/>')
            if len(pts) <= 12:
                for a, b in pts:
                    self.parts.append(f'<circle cx="{a:.1f}" cy="{b:.1f}" r="3" '
                                      f'fill="{colour}"/>')
        self.legend.append((name, colour))

    def bar(self, xc, width, y0, y1, colour):
        top, bottom = self.y(y1), self.y(y0)
        self.parts.append(f'<rect x="{self.x(xc) - width / 2:.1f}" y="{top:.1f}" '
                          f'width="{width:.1f}" height="{max(0.0, bottom - top):.1f}" '
                          f'fill="{colour}"/>')

    def write(self, path, note=None):
        for i, (name, colour) in enumerate(self.legend):
            y = TOP + 10 + 18 * i
            self.parts.append(f'<rect x="{W - RIGHT + 12}" y="{y - 9}" width="12" height="12" '
                              f'fill="{colour}"/>')
            self.parts.append(f'<text x="{W - RIGHT + 30}" y="{y + 1}" font-size="11">'
                              f'{escape(name)}</text>')
        if note:
            self.parts.append(f'<text x="{LEFT}" y="{H - 30}" font-size="10" fill="#555">'
                              f'{escape(note)}</text>')
        body = "\n".join(self.parts)
        with open(path, "w") as f:
            f.write(f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
                    f'viewBox="0 0 {W} {H}" font-family="sans-serif">\n'
                    f'<rect width="{W}" height="{H}" fill="white"/>\n{body}\n</svg>\n')


def fig4(d):
    rows = read(os.path.join(d, "fig4.csv"))
    n = [int(r["cameras"]) for r in rows]
    per = [float(r["per_image_ms"]) for r in rows]
    fus = [float(r["fusion_ms"]) for r in rows]
    c = Chart("Fig. 4: cycle time vs depth cameras (level 0, one processor)", "depth cameras",
              "mean cycle time (ms)", 0.5, max(n) + 0.5, max(p + f for p, f in zip(per, fus)))
    for i, k in enumerate(n):
        c.bar(k, 34, 0, per[i], COLOURS[0])
        c.bar(k, 34, per[i], per[i] + fus[i], COLOURS[1])
    c.legend = [("per-image A.a-B.a", COLOURS[0]), ("fusion A.e-C.c", COLOURS[1])]
    c.xticks(n)
    c.write(os.path.join(d, "fig4.svg"), f"{rows[0]['frames']} frames per point")


def fig6(d):
    rows = read(os.path.join(d, "fig6.csv"))
    t = [float(r["t_s"]) for r in rows]
    cols = [("truth_m", "true distance", COLOURS[7], True),
            ("depth_objects_m", "from depth", COLOURS[0], False),
            ("segmentation_objects_m", "segmentation only", COLOURS[1], False),
            ("depth_reported_m", "depth, reported", COLOURS[2], True),
            ("segmentation_reported_m", "segm. only, reported", COLOURS[3], True)]
    ymax = max((num(r[k]) or 0) for r in rows for k, _, _, _ in cols)
    c = Chart("Fig. 6: one depth camera, depth vs segmentation only", "scenario time (s)",
              "distance robot - object (m)", min(t), max(t), ymax)
    for k, name, col, dash in cols:
        c.line(t, [num(r[k]) for r in rows], name, col, dash)
    c.xticks(ticks(min(t), max(t)))
    c.write(os.path.join(d, "fig6.svg"),
            "solid: distance to the person's detection (unseen space left out, as the paper)")


def fig7(d):
    rows = read(os.path.join(d, "fig7.csv"))
    f = [int(r["frame"]) for r in rows]
    cols = [("truth_m", "true distance", COLOURS[7], True),
            ("camera1_level5_m", "camera 1, level 5", COLOURS[0], False),
            ("camera2_level5_m", "camera 2, level 5", COLOURS[1], False),
            ("level5_cc_m", "level 5, C.c", COLOURS[4], True),
            ("fused_m", "fused, level 3", COLOURS[2], False),
            ("camera1_objects_m", "camera 1 alone, to box", COLOURS[5], True),
            ("camera2_objects_m", "camera 2 alone, to box", COLOURS[6], True),
            ("fused_objects_m", "fused, to the box only", COLOURS[3], False)]
    cols = [col for col in cols if col[0] in rows[0]]
    ymax = max((num(r[k]) or 0) for r in rows for k, _, _, _ in cols)
    c = Chart("Fig. 7: two depth cameras, image-based vs fused", "frame", "distance (m)",
              min(f), max(f), ymax)
    for k, name, col, dash in cols:
        c.line(f, [num(r[k]) for r in rows], name, col, dash)
    c.xticks(ticks(min(f), max(f)))
    c.write(os.path.join(d, "fig7.svg"))


def fig8(d):
    rows = read(os.path.join(d, "fig8.csv"))
    lv = [int(r["level"]) for r in rows]
    parts = [("camera_ms", "camera (slowest)"), ("transfer_ms", "transfer"),
             ("gateway_ms", "gateway")]
    tot = [sum(float(r[k]) for k, _ in parts) for r in rows]
    c = Chart("Fig. 8: cycle time per level, two depth cameras", "distributed processing level",
              "mean cycle time (ms)", -0.5, 5.5, max(tot))
    for r, x in zip(rows, lv):
        y = 0.0
        for i, (k, _) in enumerate(parts):
            v = float(r[k])
            c.bar(x, 50, y, y + v, COLOURS[i])
            y += v
    c.legend = [(name, COLOURS[i]) for i, (_, name) in enumerate(parts)]
    c.xticks(lv)
    c.write(os.path.join(d, "fig8.svg"), f"{rows[0]['frames']} cycles per level")


def fig9(d):
    rows = read(os.path.join(d, "fig9.csv"))
    n = sorted({int(r["cameras"]) for r in rows})
    ymax = max(float(r["cycle_ms"]) for r in rows)
    c = Chart("Fig. 9: cycle time vs number of cameras", "depth cameras", "mean cycle time (ms)",
              min(n) - 0.5, max(n) + 0.5, ymax)
    for level in range(6):
        sel = sorted((int(r["cameras"]), float(r["cycle_ms"])) for r in rows
                     if int(r["level"]) == level)
        if sel:
            c.line([a for a, _ in sel], [b for _, b in sel], f"level {level}", COLOURS[level])
    c.xticks(n)
    c.write(os.path.join(d, "fig9.svg"), f"{rows[0]['frames']} cycles per point")


def ticks(lo, hi, count=5):
    """Round tick values from lo to hi, about `count` of them."""
    step = nice_max((hi - lo) / count) if hi > lo else 1.0
    t = math.ceil(lo / step) * step
    out = []
    while t <= hi + 1e-9:
        out.append(round(t, 6))
        t += step
    return out


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    made = 0
    for name, fn in (("fig4", fig4), ("fig6", fig6), ("fig7", fig7), ("fig8", fig8),
                     ("fig9", fig9)):
        if os.path.exists(os.path.join(d, name + ".csv")):
            fn(d)
            made += 1
    if made == 0:
        print(f"plot_figures.py: no fig*.csv in {d}", file=sys.stderr)
        return 1
    print(f"plot_figures.py: {made} figures in {d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
