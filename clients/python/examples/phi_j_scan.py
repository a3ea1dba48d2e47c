#!/usr/bin/env python3
"""A QS scan of the jammed fraction over phi at two sizes, fitted for phi_J.

    SHEARJAM_SERVER=http://127.0.0.1:8080 python3 phi_j_scan.py [CAMPAIGN]
"""
import sys

from shearjam_client import Client, ShearjamError

name = sys.argv[1] if len(sys.argv) > 1 else "example-scan"
client = Client.from_env()  # SHEARJAM_SERVER, SHEARJAM_TOKEN_FILE
campaign = {
    "campaign": name,
    "defaults": {"method": "qs", "mu": 0.0, "strain_transient": 0.02, "strain_measure": 0.08,
                 "series_blocks": 8, "qs.dgamma": 1e-3, "qs.relax": "fire"},
    "sweeps": [{"N": [32, 64], "phi": {"linspace": [0.80, 0.88, 5]}, "seed": [1, 2]}],
}
submitted = client.submit(campaign)  # a re-run submits nothing new
print(f"{submitted['new']} new jobs, {submitted['duplicates']} already known")

counts = client.wait(name)  # percentage and ETA on stderr
if counts["failed"]:
    sys.exit(f"{counts['failed']} jobs failed: client.retry({name!r}) puts them back in the queue")

points = client.points(name, method="qs", mu=0)
for p in points:
    print(f"N={p['N']:<4} phi={p['phi']:.3f}  jammed fraction {p['jammed_fraction']:.2f}  ({p['seeds']} seeds)")
try:
    frame = points.to_dataframe()  # when pandas is installed
    print(frame.groupby("N")["jammed_fraction"].mean())
except ImportError:
    pass

try:
    fit = client.fit(name, "jammed_fraction")
except ShearjamError as e:  # e.g. a BadRequest naming the field
    sys.exit(f"no fit: {e}")
phi_j = fit["result"].get("params", {}).get("phi_J", {})
print(f"fit #{fit['id']} ({fit['status']}): phi_J = {phi_j.get('value', float('nan')):.4f}"
      f" +/- {phi_j.get('stderr') or float('nan'):.4f}")
