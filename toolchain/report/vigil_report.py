#!/usr/bin/python3
"""Vigil run report: one self-contained HTML page from a run's output folder.

usage: vigil_report.py DIR [--out FILE] [--max-points N]

Reads (formats: gateway/web/WEB.md, gateway/service/cycle_log.hpp):
  DIR/cycles.jsonl     one JSON object per gateway cycle (required)
  DIR/truth.jsonl      the simulator's truth per time step: t, min_distance_m (optional)
  DIR/snapshots.jsonl  3D scenes of selected cycles (vigil-gateway --snapshots-jsonl; optional)
  DIR/summary.json     the HIL runner's summary (optional)
Writes DIR/report.html (or --out): inline SVG plots (reported vs true distance, speed limit,
per-step cycle times, camera ages) and 3D snapshots at key moments (first, closest approach,
state changes) drawn by the web view's own scene code (gateway/web/scene.js, inlined): fused
unknown objects blue, robot orange, minimum-distance line red. Long runs are decimated to
--max-points per series, keeping each bucket's minimum and maximum (a minimum is never lost).

Exit status: 0 written; 2 bad arguments or a missing/malformed input (the message names the file
and line). Python 3 standard library only.
"""
import argparse
import html
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE_JS = os.path.normpath(os.path.join(HERE, "..", "..", "gateway", "web", "scene.js"))
MAX_SNAPSHOTS = 8


class InputError(Exception):
    pass


def read_jsonl(path, required_keys, optional=False):
    """Rows of a JSON Lines file; InputError naming file:line for anything malformed."""
    if not os.path.exists(path):
        if optional:
            return None
        raise InputError(f"{path}: missing (expected one JSON object per line)")
    rows = []
    with open(path, encoding="utf-8", errors="replace") as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except ValueError as e:
                raise InputError(f"{path}:{n}: not JSON: {e}") from None
            if not isinstance(row, dict):
                raise InputError(f"{path}:{n}: expected a JSON object, got {type(row).__name__}")
            for k in required_keys:
                if k not in row:
                    raise InputError(f"{path}:{n}: missing key '{k}'")
            if not isinstance(row["t"], (int, float)) or not math.isfinite(row["t"]):
                raise InputError(f"{path}:{n}: t: expected a number of seconds, got {row['t']!r}")
            row["_line"] = n
            rows.append(row)
    if not rows and not optional:
        raise InputError(f"{path}: empty")
    return rows


def number(row, key, path):
    v = row.get(key)
    if v is None:
        return None
    if not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(f"{path}:{row['_line']}: {key}: expected a number or null, got {v!r}")
    return float(v)


def decimate(points, max_points):
    """points: [(x, y)] in x order, y may be None. Keeps per bucket the min and max y (in order)."""
    if len(points) <= max_points:
        return points
    out = []
    per = max(1, (len(points) * 2) // max_points)
    for i in range(0, len(points), per):
        b = points[i:i + per]
        vals = [p for p in b if p[1] is not None]
        if len(vals) < len(b):
            out.append((b[0][0], None))  # keep gaps visible
        if not vals:
            continue
        lo = min(vals, key=lambda p: p[1])
        hi = max(vals, key=lambda p: p[1])
        out.extend(sorted({lo, hi}, key=lambda p: p[0]))
    return out


def interpolate(ts, vs, t):
    """Linear interpolation of truth at t (None outside or over a gap)."""
    import bisect
    i = bisect.bisect_left(ts, t)
    if i < len(ts) and ts[i] == t:
        return vs[i]
    if i == 0 or i == len(ts):
        return None
    a, b = vs[i - 1], vs[i]
    if a is None or b is None:
        return None
    w = (t - ts[i - 1]) / (ts[i] - ts[i - 1])
    # The smaller of the neighbours' interpolation and their minimum would hide nothing either
    # way; interpolation is what the truth is between steps.
    return a + w * (b - a)


COLOURS = ["#2858dc", "#0a9a30", "#e08a00", "#8a2be2", "#c01010", "#008b8b", "#555"]


def svg_plot(title, series, x0, x1, y_label, y_min=0.0, y_max=None, stops=(), width=900,
             height=270, x_label="t (s)"):
    """series: [(name, colour, [(x, y)], dashed)]. stops: [(t0, t1)] shaded red."""
    L, R, T, B = 64, 16, 40, 34
    ys = [y for _, _, pts, _ in series for _, y in pts if y is not None]
    if y_max is None:
        y_max = max(ys) if ys else 1.0
        y_max = y_max * 1.05 if y_max > 0 else 1.0
    if y_max <= y_min:
        y_max = y_min + 1.0
    if x1 <= x0:
        x1 = x0 + 1.0

    def X(x):
        return L + (x - x0) / (x1 - x0) * (width - L - R)

    def Y(y):
        return height - B - (y - y_min) / (y_max - y_min) * (height - T - B)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'class="plot"><text x="{L}" y="16" class="title">{html.escape(title)}</text>']
    for a, b in stops:
        out.append(f'<rect x="{X(a):.1f}" y="{T}" width="{max(0.5, X(b) - X(a)):.1f}" '
                   f'height="{height - T - B}" fill="rgba(220,40,40,0.12)"/>')
    for k in range(5):
        y = y_min + (y_max - y_min) * k / 4
        out.append(f'<line x1="{L}" x2="{width - R}" y1="{Y(y):.1f}" y2="{Y(y):.1f}" '
                   f'stroke="#e4e4e4"/><text x="{L - 6}" y="{Y(y) + 4:.1f}" '
                   f'text-anchor="end">{y:.3g}</text>')
    step = nice_step((x1 - x0) / 8)
    x = math.ceil(x0 / step) * step
    while x <= x1 + 1e-9:
        out.append(f'<text x="{X(x):.1f}" y="{height - B + 16}" text-anchor="middle">{x:.3g}</text>')
        x += step
    out.append(f'<text x="{width - R}" y="{height - 4}" text-anchor="end">{html.escape(x_label)}</text>'
               f'<text x="12" y="{T + (height - T - B) / 2:.0f}" transform="rotate(-90 12 '
               f'{T + (height - T - B) / 2:.0f})" text-anchor="middle">{html.escape(y_label)}</text>')
    lx = L
    for name, colour, pts, dashed in series:
        d, pen = [], False
        for px, py in pts:
            if py is None:
                pen = False
                continue
            d.append(f'{"L" if pen else "M"}{X(px):.1f},{Y(min(max(py, y_min), y_max)):.1f}')
            pen = True
        dash = ' stroke-dasharray="5,3"' if dashed else ""
        out.append(f'<path d="{" ".join(d)}" fill="none" stroke="{colour}" stroke-width="1.4"'
                   f'{dash}/>')
        out.append(f'<text x="{lx}" y="32" fill="{colour}">— {html.escape(name)}</text>')
        lx += 14 + 7 * len(name)
    out.append("</svg>")
    return "".join(out)


def nice_step(raw):
    if raw <= 0:
        return 1.0
    e = 10 ** math.floor(math.log10(raw))
    for m in (1, 2, 5, 10):
        if raw <= m * e:
            return m * e
    return 10 * e


def percentile(vals, p):
    if not vals:
        return None
    s = sorted(vals)
    return s[min(len(s) - 1, int(round(p / 100 * (len(s) - 1))))]


def pick_snapshots(snaps, path):
    """Key moments: first, closest approach, each state change (then every, up to the cap)."""
    if not snaps:
        return []
    for s in snaps:
        for k in ("cycle", "state"):
            if k not in s:
                raise InputError(f"{path}:{s['_line']}: missing key '{k}'")
        number(s, "distance_m", path)
    chosen = {}
    chosen[snaps[0]["cycle"]] = "first"
    with_d = [s for s in snaps if s.get("distance_m") is not None]
    if with_d:
        c = min(with_d, key=lambda s: s["distance_m"])
        chosen[c["cycle"]] = "closest approach"
    for s in snaps:
        if len(chosen) >= MAX_SNAPSHOTS:
            break
        if s.get("reason") == "state" and s["cycle"] not in chosen:
            chosen[s["cycle"]] = "state change to " + s["state"]
    for s in snaps:  # fill with the latest ones if there is room
        if len(chosen) >= MAX_SNAPSHOTS:
            break
        if s is snaps[-1] and s["cycle"] not in chosen:
            chosen[s["cycle"]] = "last"
    by_cycle = {s["cycle"]: s for s in snaps}
    return [(by_cycle[c], why) for c, why in sorted(chosen.items())]


def limits_table(cycles, rows=8):
    """The most frequent origins of the distance: the fused group with each fused camera's kind
    at the closest point, or the level-5 camera whose distance was taken."""
    counts, n = {}, 0
    for c in cycles:
        if c.get("distance_m") is None:
            continue
        cams = [k for k in c.get("cameras") or [] if isinstance(k, dict)]
        if c.get("source") == "fused":
            key = "fused group: " + ", ".join(
                f"camera {k.get('id')} {k.get('closest') or '–'}" for k in cams
                if k.get("use") == "fused")
        elif c.get("source") == "level5":
            own = next((k for k in cams if k.get("id") == c.get("source_camera")), {})
            key = f"camera {c.get('source_camera')} at level 5: its own closest {own.get('closest') or '–'}"
        else:
            continue
        counts[key] = counts.get(key, 0) + 1
        n += 1
    if n == 0:
        return "<p>no cycle with a distance</p>"
    top = sorted(counts.items(), key=lambda kv: -kv[1])[:rows]
    return ("<table><tr><th>closest point</th><th>cycles</th></tr>" + "".join(
        f"<tr><td>{html.escape(k)}</td><td>{v} ({100 * v / n:.0f} %)</td></tr>" for k, v in top) +
        "</table>")


def build(dir_, max_points):
    cpath = os.path.join(dir_, "cycles.jsonl")
    cycles = read_jsonl(cpath, ["t", "cycle", "distance_m", "speed_limit", "state"])
    tpath = os.path.join(dir_, "truth.jsonl")
    truth = read_jsonl(tpath, ["t", "min_distance_m"], optional=True)
    spath = os.path.join(dir_, "snapshots.jsonl")
    snaps = read_jsonl(spath, ["t"], optional=True)
    summary = None
    mpath = os.path.join(dir_, "summary.json")
    if os.path.exists(mpath):
        try:
            with open(mpath, encoding="utf-8") as f:
                summary = json.load(f)
        except ValueError as e:
            raise InputError(f"{mpath}: not JSON: {e}") from None
        if not isinstance(summary, dict):
            raise InputError(f"{mpath}: expected a JSON object")

    # Plots count time from the first cycle (the files' t may be seconds of CLOCK_MONOTONIC).
    origin = cycles[0]["t"]
    for row in cycles + (truth or []):
        row["t"] -= origin
    t0, t1 = cycles[0]["t"], cycles[-1]["t"]
    reported, at_send, limit, stops = [], [], [], []
    stop_start = None
    for c in cycles:
        d = number(c, "distance_m", cpath)
        v = number(c, "speed_limit", cpath)
        reported.append((c["t"], d))
        at_send.append((c["t"], number(c, "distance_at_send_m", cpath)))
        limit.append((c["t"], v))
        if c["state"] == "protective_stop" and stop_start is None:
            stop_start = c["t"]
        if c["state"] != "protective_stop" and stop_start is not None:
            stops.append((stop_start, c["t"]))
            stop_start = None
    if stop_start is not None:
        stops.append((stop_start, t1))
    stop_time = sum(b - a for a, b in stops)

    series = [("reported (capture)", COLOURS[0], decimate(reported, max_points), False),
              ("reported (aged to send)", "#7fa0ff", decimate(at_send, max_points), True)]
    ratio_worst, violations, min_true = None, [], None
    if truth:
        tt = [r["t"] for r in truth]
        tv = [number(r, "min_distance_m", tpath) for r in truth]
        series.append(("true", "#111", decimate(list(zip(tt, tv)), max_points), False))
        finite = [v for v in tv if v is not None]
        min_true = min(finite) if finite else None
        for c, (t, d) in zip(cycles, at_send):
            if d is None:
                continue
            truth_t = interpolate(tt, tv, t)
            if truth_t is None:
                continue
            if d > truth_t + 1e-6:
                violations.append((c["cycle"], t, d, truth_t))
            if truth_t > 0:
                r = d / truth_t
                ratio_worst = r if ratio_worst is None else max(ratio_worst, r)
    dist_svg = svg_plot("Minimum distance robot ↔ unknown objects (red: protective stop)", series,
                        t0, t1, "distance (m)", stops=stops)
    limit_svg = svg_plot("Speed limit sent (override fraction)",
                         [("speed limit", COLOURS[1], decimate(limit, max_points), False)], t0, t1,
                         "limit (0..1)", y_max=1.05, stops=stops)

    step_names = []
    for c in cycles:
        for k in (c.get("steps_us") or {}):
            if k not in step_names:
                step_names.append(k)
    step_series, step_rows = [], []
    cyc = [(c["t"], number(c, "cycle_us", cpath)) for c in cycles]
    if any(v is not None for _, v in cyc):
        step_series.append(("cycle", "#111", decimate(cyc, max_points), False))
        vals = [v for _, v in cyc if v is not None]
        step_rows.append(("cycle", percentile(vals, 50), percentile(vals, 99), max(vals)))
    for i, k in enumerate(step_names):
        pts = [(c["t"], (c.get("steps_us") or {}).get(k)) for c in cycles]
        for c, (_, v) in zip(cycles, pts):
            if v is not None and not isinstance(v, (int, float)):
                raise InputError(f"{cpath}:{c['_line']}: steps_us.{k}: expected a number")
        step_series.append((k, COLOURS[i % len(COLOURS)], decimate(pts, max_points), False))
        vals = [v for _, v in pts if v is not None]
        if vals:
            step_rows.append((k, percentile(vals, 50), percentile(vals, 99), max(vals)))
    steps_svg = svg_plot("Cycle time per step (µs)", step_series, t0, t1, "µs") \
        if step_series else "<p>no per-step timings in cycles.jsonl</p>"

    cams = {}
    for c in cycles:
        for cam in c.get("cameras") or []:
            if not isinstance(cam, dict) or "id" not in cam:
                raise InputError(f"{cpath}:{c['_line']}: cameras: expected objects with an id")
            cams.setdefault(cam["id"], []).append((c["t"], cam.get("age_ms")))
    cam_series = [(f"camera {cid}", COLOURS[i % len(COLOURS)], decimate(pts, max_points), False)
                  for i, (cid, pts) in enumerate(sorted(cams.items()))]
    ages_svg = svg_plot("Age of each camera's frame in use (ms)", cam_series, t0, t1, "ms") \
        if cam_series else "<p>no camera records</p>"

    limits_html = limits_table(cycles)

    picked = pick_snapshots(snaps, spath) if snaps else []
    snap_html = []
    for k, (s, why) in enumerate(picked):
        d = s.get("distance_m")
        snap = {key: s[key] for key in s if key != "_line"}
        # Inside <script>: "</" would end it early.
        snap_json = json.dumps(snap, separators=(",", ":")).replace("</", "<\\/")
        snap_html.append(
            f'<figure><canvas id="snap{k}" width="440" height="330"></canvas><figcaption>'
            f'{html.escape(why)}: cycle {s["cycle"]}, t {s["t"] - origin:.2f} s, distance '
            f'{"none" if d is None else f"{d:.3f} m"}, {html.escape(s["state"])}</figcaption>'
            f'<script type="application/json" id="snapdata{k}">'
            f'{snap_json}</script></figure>')

    rows = [("cycles", f"{len(cycles)} over {t1 - t0:.2f} s (t = 0: cycle {cycles[0]['cycle']}, "
                       f"at {origin:.3f} s in the files)"),
            ("minimum reported distance",
             fmt_m(min((d for _, d in reported if d is not None), default=None))),
            ("minimum true distance", fmt_m(min_true) if truth else "no truth.jsonl"),
            ("worst reported (aged) / true",
             f"{ratio_worst:.3f}" if ratio_worst is not None else "–"),
            ("cycles with reported > true", f"{len(violations)}" if truth else "–"),
            ("time in protective stop", f"{stop_time:.2f} s ({100 * stop_time / max(t1 - t0, 1e-9):.0f} %)"),
            ("snapshots", f"{len(snaps)} recorded, {len(picked)} shown" if snaps
             else "no snapshots.jsonl")]
    summary_html = ""
    if summary:
        summary_html = "<h2>Runner summary</h2><table>" + "".join(
            f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(json.dumps(v))}</td></tr>"
            for k, v in summary.items()) + "</table>"
    viol_html = ""
    if violations:
        viol_html = ('<p class="bad">Reported distance above the truth in these cycles '
                     '(cycle, t, reported, true):</p><pre>' + "\n".join(
                         f"{c} {t:.3f} {d:.4f} {tr:.4f}" for c, t, d, tr in violations[:50]) +
                     "</pre>")
    scene_js = ""
    if picked:
        try:
            with open(SCENE_JS, encoding="utf-8") as f:
                scene_js = f.read()
        except OSError as e:
            raise InputError(f"{SCENE_JS}: {e.strerror} (the web view's scene code)") from None
    step_table = "".join(f"<tr><th>{html.escape(n)}</th><td>{fmt_us(a)}</td><td>{fmt_us(b)}</td>"
                         f"<td>{fmt_us(c)}</td></tr>" for n, a, b, c in step_rows)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Vigil run report: {html.escape(os.path.basename(os.path.abspath(dir_)))}</title>
<style>
body {{ font-family: sans-serif; margin: 16px; color: #222; max-width: 1400px; }}
table {{ border-collapse: collapse; margin: 8px 0; }} td, th {{ border: 1px solid #ddd; padding: 3px 8px; text-align: left; }}
svg.plot {{ display: block; margin: 8px 0; font-size: 11px; font-family: sans-serif; }}
svg .title {{ font-weight: bold; font-size: 12px; }}
figure {{ display: inline-block; margin: 6px; }} canvas {{ border: 1px solid #ccc; }}
.bad {{ color: #c01010; font-weight: bold; }}
</style></head><body>
<h1>Vigil run report</h1>
<p>{html.escape(os.path.abspath(dir_))}</p>
<table>{"".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in rows)}</table>
{viol_html}
<h2>Distance and speed limit</h2>
{dist_svg}
{limit_svg}
<h2>What limits the distance</h2>
<p>Per cycle with a distance, where it came from and what each camera has at the closest point
(cycles.jsonl "closest"): <i>unknown</i> a detected object's cone, <i>unseen</i> space the camera
cannot see, <i>robot_shadow</i> the space behind the robot from that camera. A fused closest point
that every camera has only as unseen or shadow is space nobody sees: more or other camera
positions, not a better algorithm, make it smaller.</p>
{limits_html}
<h2>Cycle times</h2>
<table><tr><th>step</th><th>median</th><th>p99</th><th>max</th></tr>{step_table}</table>
{steps_svg}
<h2>Camera ages</h2>
{ages_svg}
<h2>3D snapshots</h2>
<p>Fused unknown objects blue, robot orange, minimum-distance line red, closest fused piece dashed,
guarded volumes green.
Drag to rotate.</p>
{"".join(snap_html) if snap_html else "<p>no snapshots (vigil-gateway --snapshots-jsonl)</p>"}
{summary_html}
<script>
{scene_js}
</script>
<script>
(function () {{
  if (typeof VigilScene === "undefined") return;
  for (var k = 0; ; k++) {{
    var c = document.getElementById("snap" + k);
    if (!c) break;
    (function (canvas, scene) {{
      var view = VigilScene.defaultView();
      var redraw = function () {{ VigilScene.draw(canvas, scene, view); }};
      VigilScene.attach(canvas, view, redraw);
      redraw();
    }})(c, JSON.parse(document.getElementById("snapdata" + k).textContent));
  }}
}})();
</script>
</body></html>
"""
    return page


def fmt_m(v):
    return "–" if v is None else f"{v:.3f} m"


def fmt_us(v):
    return "–" if v is None else f"{v:.0f} µs"


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--out")
    ap.add_argument("--max-points", type=int, default=1500)
    a = ap.parse_args(argv)
    if a.max_points < 10:
        print("vigil_report: --max-points: expected at least 10", file=sys.stderr)
        return 2
    if not os.path.isdir(a.dir):
        print(f"vigil_report: {a.dir}: not a directory", file=sys.stderr)
        return 2
    try:
        page = build(a.dir, a.max_points)
    except InputError as e:
        print(f"vigil_report: {e}", file=sys.stderr)
        return 2
    out = a.out or os.path.join(a.dir, "report.html")
    with open(out, "w", encoding="utf-8") as f:
        f.write(page)
    print(f"vigil_report: wrote {out} ({len(page) // 1024} KiB)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
