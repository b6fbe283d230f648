#!/usr/bin/python3
"""tools/plot-wall-loads on a synthetic output file (layout: docs/output-format.md) whose answers are
known by construction: a [silo]'s walls (bin_x0 .. bin_y1, hopper_x0 .. hopper_y1, outlet), each with
a 4 x 2 load map of 0.1 m x 0.05 m cells, series rows every 0.1 s from 0 to 1 s.
- Filled (t <= 0.5 s): cell (row r, column c) of wall w holds p = 100 + 10 r + w Pa; the up-shear is
  -0.3 p, the friction ratio 0.6.
- Discharge (t >= 0.6 s): 1.2 p, except bin_x0's row 0, column 1 at 1.5 p (the switch peak).
The tool must print the window's area-weighted mean pressure per wall (exact here: every cell has the
same area), the largest switch ratio 1.500 and its cell, the ratio at the transition (bin_x0's lowest
row: (1.5 + 1.2)/2 = 1.350), and write its PNG; bad input exits 2 with a message.
"""
import os
import re
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

TOOL = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "plot-wall-loads")
WALLS = ["bin_x0", "bin_y0", "bin_x1", "bin_y1", "hopper_x0", "hopper_y0", "hopper_x1", "hopper_y1", "outlet"]
ROWS, COLUMNS = 4, 2
TIMES = np.round(np.arange(11) * 0.1, 10)


def filled_pressure():
    p = np.zeros((len(WALLS), ROWS, COLUMNS))
    for w in range(len(WALLS)):
        for r in range(ROWS):
            p[w, r, :] = 100.0 + 10.0 * r + w
    return p


def write_file(path):
    filled = filled_pressure()
    pressure = np.zeros((len(TIMES), len(WALLS), ROWS, COLUMNS))
    for k, t in enumerate(TIMES):
        if t <= 0.5:
            pressure[k] = filled
        else:
            pressure[k] = 1.2 * filled
            pressure[k, 0, 0, 1] = 1.5 * filled[0, 0, 1]
    pressure[0] = np.nan  # the row at t = 0 covers no steps
    shear = np.stack([np.zeros_like(pressure), -0.3 * pressure], axis=-1)
    with h5py.File(path, "w") as h5:
        h5["walls/name"] = np.array([n.encode() for n in WALLS], dtype="S12")
        h5["series/time"] = TIMES
        h5["series/wall_map_pressure"] = pressure
        h5["series/wall_map_shear"] = shear
        h5["series/wall_map_friction_ratio"] = np.where(np.isfinite(pressure), 0.6, np.nan)
        h5["wall_stress/map_area"] = np.full((len(WALLS), ROWS, COLUMNS), 0.1 * 0.05)
        h5["wall_stress/map_across_range"] = np.tile([0.0, 0.1], (len(WALLS), 1))
        h5["wall_stress/map_up_range"] = np.tile([0.0, 0.4], (len(WALLS), 1))
        origin = np.zeros((len(WALLS), 3))
        origin[:4, 2] = 0.4   # bin walls from z = 0.4 up, hopper walls from 0 (vertical here, for simple heights)
        h5["wall_stress/map_origin"] = origin
        h5["wall_stress/map_up_axis"] = np.tile([0.0, 0.0, 1.0], (len(WALLS), 1))


def run(*args):
    return subprocess.run(["/usr/bin/python3", TOOL, *args], capture_output=True, text=True)


class WallLoads(unittest.TestCase):
    def test_maps_profiles_and_switch(self):
        with tempfile.TemporaryDirectory() as work:
            path = os.path.join(work, "out.h5")
            write_file(path)
            png = os.path.join(work, "loads.png")
            done = run(path, "--window", "0.1,0.5", "--filling", "0.5", "--discharge", "0.6,1.0", "-o", png)
            self.assertEqual(done.returncode, 0, done.stderr)
            out = done.stdout
            self.assertIn("window: 5 series row(s), t = 0.1 .. 0.5 s; map 4 x 2 cells a wall", out)
            for w, name in enumerate(WALLS):
                line = re.search(rf"^  {name}\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)$", out, re.M)
                self.assertIsNotNone(line, f"{name} missing in:\n{out}")
                mean, peak, shear, ratio = (float(v) for v in line.groups())
                self.assertAlmostEqual(mean, 115.0 + w, places=9)       # rows 100, 110, 120, 130 (+ w)
                self.assertAlmostEqual(peak, 130.0 + w, places=9)
                self.assertAlmostEqual(shear, 0.3 * (115.0 + w), places=3)
                self.assertAlmostEqual(ratio, 0.6, places=9)
            self.assertIn("largest ratio 1.500 on bin_x0, map row 0 column 1 (z = 0.45 m)", out)
            self.assertIn("at the transition, bin_x0 row 0: 1.350", out)
            self.assertIn("at the transition, hopper_x0 row 3: 1.200", out)
            self.assertTrue(os.path.getsize(png) > 10000)

    def test_bad_input(self):
        with tempfile.TemporaryDirectory() as work:
            path = os.path.join(work, "plain.h5")
            with h5py.File(path, "w") as h5:
                h5["walls/name"] = np.array([b"floor"], dtype="S5")
                h5["series/time"] = TIMES
            done = run(path)
            self.assertEqual(done.returncode, 2)
            self.assertIn("needs map = { rows = R, columns = C }", done.stderr)
            done = run(path, "--filling", "0.5")
            self.assertEqual(done.returncode, 2)
            self.assertIn("--filling and --discharge go together", done.stderr)
            done = run(os.path.join(work, "missing.h5"))
            self.assertEqual(done.returncode, 2)
            self.assertIn("no such file", done.stderr)


if __name__ == "__main__":
    unittest.main()
