#!/usr/bin/env python3
"""Draws the scan pattern's coverage vs integration time as SVG (no third-party modules).

    build/hybridmap simulate --coverage > cov.csv && sim/plot_coverage.py cov.csv sim/coverage.svg
"""
import csv
import sys


def main(src, dst):
    with open(src) as f:
        rows = list(csv.reader(f))
    head, data = rows[0], [[float(v) for v in r] for r in rows[1:]]
    w, h, left, bottom, top, right = 560, 340, 60, 50, 20, 150
    t_max = max(r[0] for r in data)
    sx = lambda t: left + (w - left - right) * t / t_max
    sy = lambda c: h - bottom - (h - bottom - top) * c
    colours = ["#1b6ca8", "#d1495b", "#2e933c"]
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
           'font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>']
    for c in [0, 0.25, 0.5, 0.75, 1.0]:
        out.append(f'<line x1="{left}" x2="{w - right}" y1="{sy(c)}" y2="{sy(c)}" stroke="#ddd"/>')
        out.append(f'<text x="{left - 8}" y="{sy(c) + 4}" text-anchor="end">{c:.2f}</text>')
    for t in range(0, int(t_max) + 1):
        out.append(f'<text x="{sx(t)}" y="{h - bottom + 18}" text-anchor="middle">{t}</text>')
    out.append(f'<text x="{(left + w - right) / 2}" y="{h - 10}" text-anchor="middle">'
               'integration time [s]</text>')
    out.append(f'<text x="15" y="{(top + h - bottom) / 2}" text-anchor="middle" '
               f'transform="rotate(-90 15 {(top + h - bottom) / 2})">FoV coverage</text>')
    for k in range(1, len(head)):
        pts = " ".join(f"{sx(r[0]):.1f},{sy(r[k]):.1f}" for r in data)
        out.append(f'<polyline fill="none" stroke="{colours[(k - 1) % 3]}" stroke-width="2" '
                   f'points="{pts}"/>')
        y = top + 20 * k
        out.append(f'<line x1="{w - right + 10}" x2="{w - right + 30}" y1="{y}" y2="{y}" '
                   f'stroke="{colours[(k - 1) % 3]}" stroke-width="2"/>')
        out.append(f'<text x="{w - right + 35}" y="{y + 4}">{head[k].replace("cells_", "")} cells</text>')
    out.append("</svg>")
    with open(dst, "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: plot_coverage.py coverage.csv out.svg")
    main(sys.argv[1], sys.argv[2])
