#!/usr/bin/python3
"""The mass flow rate out of a silo does not depend on the fill height while the fill is well above the
outlet (Beverloo et al. 1961; Nedderman 1992, ch. 10): the hourglass effect.

Runs tests/physics/discharge.toml and fits the discharged mass against time by least squares in two
windows: from 5 % to 20 % and from 20 % to 35 % of the silo's mass discharged. The fill height (bed
surface above the floor) is measured at the start of the first window and the end of the second.
The two rates must agree within 10 % while the fill height falls by at least a quarter and stays
above 4 outlet widths. Why 10 %: the rate over 0.1 s fluctuates by about ±8 % here, so means over the
0.4 s windows scatter by a few per cent; and a liquid's rate, ∝ √H, would differ by 13 % or more when
the height falls by a quarter, so the test still tells a granular discharge from a hydrostatic one.

usage: discharge_test.py SILODEM
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

here = os.path.dirname(os.path.abspath(__file__))

OUTLET_WIDTH = 0.024


def main(silodem):
    with tempfile.TemporaryDirectory() as work:
        subprocess.run([os.path.abspath(silodem), "run", os.path.join(here, "discharge.toml"), "--quiet"], cwd=work, check=True)
        with h5py.File(os.path.join(work, "discharge.h5"), "r") as h5:
            time = h5["series/time"][()]
            removed = h5["series/removed_mass"][()]
            names = sorted(h5["snapshots"])
            # The silo's mass: the snapshot with the most particles (poured, nothing out yet).
            full = h5["snapshots"][max(names, key=lambda n: len(h5["snapshots"][n]["id"]))]
            density = h5["materials/density"][()][full["material"][()]]
            total = float((density * 4.0 / 3.0 * np.pi * full["radius"][()] ** 3).sum())

            def surface_at(t):
                name = min(names, key=lambda n: abs(h5["snapshots"][n].attrs["time"] - t))
                group = h5["snapshots"][name]
                z = group["position"][()][:, 2] + group["radius"][()]
                inside = z > 0.0  # still in the silo (the outlet plane is z = 0)
                return float(np.percentile(z[inside], 95))

            def window(low, high):
                rows = (removed >= low * total) & (removed <= high * total)
                slope = np.polyfit(time[rows], removed[rows], 1)[0]
                return slope, time[rows][0], time[rows][-1]

            early, t0, _ = window(0.05, 0.20)
            late, _, t1 = window(0.20, 0.35)
            h0, h1 = surface_at(t0), surface_at(t1)
    print(f"W from 5 to 20 % discharged: {early:.4f} kg/s (fill height {h0:.3f} m at t = {t0:.3f} s)")
    print(f"W from 20 to 35 % discharged: {late:.4f} kg/s (fill height {h1:.3f} m at t = {t1:.3f} s)")
    print(f"ratio {late / early:.4f}; outlet {OUTLET_WIDTH} m; total mass {total:.4f} kg")
    failures = []
    if abs(late / early - 1.0) > 0.10:
        failures.append(f"the rates differ by {100 * abs(late / early - 1):.1f} %, more than 10 %")
    if h1 > 0.75 * h0:
        failures.append(f"the fill fell only from {h0:.3f} to {h1:.3f} m: not a test of height dependence")
    if h1 < 4 * OUTLET_WIDTH:
        failures.append(f"the fill ended at {h1:.3f} m, below 4 outlet widths")
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
