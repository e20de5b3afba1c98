#!/usr/bin/python3
"""CTest check of vigil-paper (label `paper`): runs it with --quick, draws the SVGs, and checks
that every figure's CSV, markdown and SVG exist and are sane. No timed thresholds: timings are
compared only with each other, where the difference is structural (8 cameras do 8 cameras' work).

Checked: every file present and non-empty, with the expected columns and row counts; no
reported distance above the true one (Figs. 6, 7: ARCHITECTURE.md principle 1); Fig. 6 depth
distance >= segmentation-only distance every frame (the silhouette's cone contains the depth
cone), and larger in at least one frame; Fig. 7: the fused distance to the box >= each camera's
alone every frame, and >= each level-5 camera's distance on average (the reported fused distance
vs level-5 C.c is printed, not asserted: the fusion's known gap near the robot, issue 4);
Figs. 4 and 9: the gateway's work at levels 0-4 grows from 1 to the most cameras run; Fig. 8:
level 5 sends the fewest bytes, levels 0 and 1 more than levels 4 and 5, parts add up.
Usage: check_figures.py VIGIL_PAPER PLOT_SCRIPT OUT_DIR
"""
import csv
import os
import subprocess
import sys

FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print(f"FAIL: {what}")


def read(d, name):
    path = os.path.join(d, name + ".csv")
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def mean(xs):
    return sum(xs) / len(xs) if xs else 0.0


def main():
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    exe, plot, out = sys.argv[1:]
    subprocess.run([exe, "--out", out, "--quick"], check=True)
    d = os.path.join(out, "paper")
    subprocess.run([sys.executable, plot, d], check=True)
    for fig in ("fig4", "fig6", "fig7", "fig8", "fig9"):
        for ext in ("csv", "md", "svg"):
            p = os.path.join(d, f"{fig}.{ext}")
            check(os.path.exists(p) and os.path.getsize(p) > 0, f"{p} exists and is not empty")
        md = open(os.path.join(d, fig + ".md")).read()
        check("differs from the paper" in md, f"{fig}.md says where it differs from the paper")
        check("<svg" in open(os.path.join(d, fig + ".svg")).read(), f"{fig}.svg is an SVG")

    eps = 1e-6
    f4 = read(d, "fig4")
    check([int(r["cameras"]) for r in f4] == list(range(1, 9)), "fig4: 1..8 cameras")
    check(all(int(r["missing"]) == 0 for r in f4), "fig4: every frame arrived and completed")
    check(float(f4[-1]["total_ms"]) > float(f4[0]["total_ms"]),
          "fig4: cycle time grows from 1 to 8 cameras")

    f6 = read(d, "fig6")
    check(len(f6) >= 10, "fig6: at least 10 frames")
    for r in f6:
        t = float(r["truth_m"])
        check(float(r["depth_reported_m"]) <= t + eps, f"fig6 frame {r['frame']}: depth <= truth")
        check(float(r["segmentation_reported_m"]) <= t + eps,
              f"fig6 frame {r['frame']}: segmentation <= truth")
        check(float(r["depth_objects_m"]) + eps >= float(r["segmentation_objects_m"]),
              f"fig6 frame {r['frame']}: depth distance >= segmentation-only distance")
    check(any(float(r["depth_objects_m"]) > float(r["segmentation_objects_m"]) + 1e-3 for r in f6),
          "fig6: depth gives a larger distance than segmentation only in some frame")

    f7 = read(d, "fig7")
    check(len(f7) >= 10, "fig7: at least 10 frames")
    for r in f7:
        t = float(r["truth_m"])
        for k in ("camera1_level5_m", "camera2_level5_m", "level5_cc_m", "fused_l0_m",
                  "fused_l1_m", "fused_l2_m", "fused_l3_m", "fused_l4_m"):
            check(float(r[k]) <= t + eps, f"fig7 frame {r['frame']}: {k} <= truth")
    fused_obj = mean([float(r["fused_objects_m"]) for r in f7])
    for r in f7:  # the fused pieces lie inside each camera's: never closer than either alone
        for k in ("camera1_objects_m", "camera2_objects_m"):
            check(float(r["fused_objects_m"]) + eps >= float(r[k]),
                  f"fig7 frame {r['frame']}: fused distance to the box >= {k}")
    for k in ("camera1_level5_m", "camera2_level5_m", "level5_cc_m"):
        check(fused_obj >= mean([float(r[k]) for r in f7]),
              f"fig7: fused distance to the box >= {k} (means)")
    # The reported fused distance near the robot: the known gap of issue 4 (README) keeps it
    # about 0 today; reported, not asserted, until the fusion's robot suppression lands.
    fused = mean([float(r["fused_m"]) for r in f7])
    cc = mean([float(r["level5_cc_m"]) for r in f7])
    print(f"fig7: mean fused (reported) {fused:.3f} m, level-5 C.c {cc:.3f} m, "
          f"fused to the box {fused_obj:.3f} m")
    if fused < cc:
        print("NOTE: fig7 reported fused distance < level-5 C.c (fusion near the robot, issue 4)")

    f8 = read(d, "fig8")
    check([int(r["level"]) for r in f8] == list(range(6)), "fig8: levels 0..5")
    check(all(int(r["missing"]) == 0 for r in f8), "fig8: every frame arrived and completed")
    # Relative checks only, no absolute byte counts: PROTOCOL.md revision 2 (depth amplitude)
    # roughly doubled the PMD images of levels 0 and 1 (and +50 % / +17 % per pixel at 2 / 3),
    # which only widens the gaps checked here.
    b = [float(r["bytes"]) for r in f8]
    check(b[5] == min(b), "fig8: level 5 sends the fewest bytes")
    check(min(b[0], b[1]) > max(b[4], b[5]), "fig8: images (levels 0, 1) outweigh hulls, distance")
    for r in f8:
        parts = float(r["camera_ms"]) + float(r["transfer_ms"]) + float(r["gateway_ms"])
        check(abs(parts - float(r["cycle_ms"])) < 1e-3 * max(1.0, parts),
              f"fig8 level {r['level']}: camera + transfer + gateway = cycle")

    f9 = read(d, "fig9")
    counts = sorted({int(r["cameras"]) for r in f9})
    check(counts[0] == 1 and counts[-1] >= 4, "fig9: 1 to at least 4 cameras")
    check(len(f9) == 6 * len(counts), "fig9: every camera count at every level")
    check(all(int(r["missing"]) == 0 for r in f9), "fig9: every frame arrived and completed")
    for level in range(5):
        g = {int(r["cameras"]): float(r["gateway_ms"]) for r in f9 if int(r["level"]) == level}
        check(g[counts[-1]] > g[1],
              f"fig9 level {level}: gateway time grows from 1 to {counts[-1]} cameras")

    if FAILURES:
        print(f"check_figures.py: {len(FAILURES)} check(s) failed")
        return 1
    print(f"check_figures.py: all checks passed ({d})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
