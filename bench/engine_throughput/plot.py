#!/usr/bin/env python3
"""Throughput against N, shearjam and LAMMPS on 1 and 2 cores, from run.py's --json output.
usage: /usr/bin/python3 bench/engine_throughput/plot.py RESULT.json OUT.png"""
import json, sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    res = json.load(open(sys.argv[1]))
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for code, marker in (("shearjam", "o"), ("lammps", "s")):
        for t, style in ((1, "-"), (2, "--")):
            pts = sorted((r["N"], r[code] / 1e6) for r in res["rows"] if r["threads"] == t and code in r)
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], style, marker=marker,
                        label=f"{'LAMMPS' if code == 'lammps' else 'shearjam'}, {t} core{'s' if t > 1 else ''}")
    ax.set_xscale("log")
    ax.set_xlabel("N (disks)")
    ax.set_ylabel("M particle-steps / s")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    date = next((h for h in res["header"] if h.startswith("- date")), "")
    ax.set_title(f"Sheared disks, phi = 0.84, mu = {res['mu']:g} ({date[8:18]})", fontsize=9)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
