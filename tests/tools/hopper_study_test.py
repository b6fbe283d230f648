#!/usr/bin/python3
"""tools/hopper-study's measurements (its measure()) on a synthetic output file whose answers are known:
a bin 0.1 m x 0.1 m (z 0.05 .. 0.3) over a hopper, 4 x 2 load-map cells a wall, series rows every 0.01 s.
- The sensor's mass rises at 2 kg/s from t = 0.5 s: rate 2 kg/s (exact: a straight line).
- Filled (t <= 0.5 s): the bin walls' lowest map row at 100 Pa, the hopper walls' top row at 200 Pa;
  discharging 150 and 300 Pa: the transition pressures and their ratio 1.5.
- Snapshots in the steady part: beads within one diameter of a bin wall fall at 0.5 m/s, those in the
  central quarter at 1 m/s, all in the 3 cm above the transition: the mass-flow index is 0.5.
"""
import importlib.machinery
import importlib.util
import os
import sys
import tempfile
import unittest

import h5py
import numpy as np

sys.dont_write_bytecode = True
TOOL = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "hopper-study")
loader = importlib.machinery.SourceFileLoader("hopper_study", TOOL)
spec = importlib.util.spec_from_loader("hopper_study", loader)
hs = importlib.util.module_from_spec(spec)
loader.exec_module(hs)

WALLS = ["bin_x0", "bin_x1", "bin_y0", "bin_y1", "hopper_x0", "hopper_x1", "hopper_y0", "hopper_y1", "outlet"]
ROWS, COLUMNS = 4, 2
TIMES = np.round(np.arange(101) * 0.01, 10)
RADIUS = 0.003


def vertices(name):
    if name.startswith("bin_"):
        side, sign = name[-2], -1 if name[-1] == "0" else 1
        if side == "x":
            return [[0.05 * sign, -0.05, 0.05], [0.05 * sign, 0.05, 0.05], [0.05 * sign, 0.05, 0.3], [0.05 * sign, -0.05, 0.3]]
        return [[-0.05, 0.05 * sign, 0.05], [0.05, 0.05 * sign, 0.05], [0.05, 0.05 * sign, 0.3], [-0.05, 0.05 * sign, 0.3]]
    if name.startswith("hopper_"):
        return [[-0.05, -0.05, 0.05], [0.05, -0.05, 0.05], [0.025, -0.025, 0.0], [-0.025, -0.025, 0.0]]
    return [[-0.025, -0.025, 0.0], [0.025, -0.025, 0.0], [0.025, 0.025, 0.0], [-0.025, 0.025, 0.0]]


def write_file(path):
    pressure = np.zeros((len(TIMES), len(WALLS), ROWS, COLUMNS))
    for k, t in enumerate(TIMES):
        discharging = t > 0.5
        for w, name in enumerate(WALLS):
            if name.startswith("bin_"):
                pressure[k, w, 0, :] = 150.0 if discharging else 100.0
            elif name.startswith("hopper_"):
                pressure[k, w, ROWS - 1, :] = 300.0 if discharging else 200.0
    up = np.tile([0.0, 0.0, 1.0], (len(WALLS), 1))
    up[-1] = [0.0, 1.0, 0.0]  # the outlet is horizontal
    origin = np.array([vertices(n)[0] if not n.startswith("hopper_") else [0.0, 0.0, 0.0] for n in WALLS], dtype=float)
    with h5py.File(path, "w") as h5:
        h5["walls/name"] = np.array([n.encode() for n in WALLS], dtype="S9")
        h5["walls/vertices"] = np.array([vertices(n) for n in WALLS], dtype=float)
        h5["materials/density"] = np.array([2500.0])
        h5["series/time"] = TIMES
        h5["series/sensor_total_mass"] = np.maximum(TIMES - 0.5, 0.0)[:, None] * 2.0
        h5["series/wall_map_pressure"] = pressure
        h5["series/wall_map_shear"] = np.zeros(pressure.shape + (2,))
        h5["series/wall_map_friction_ratio"] = np.zeros(pressure.shape)
        h5["wall_stress/map_area"] = np.full((len(WALLS), ROWS, COLUMNS), 1e-3)
        h5["wall_stress/map_across_range"] = np.tile([0.0, 0.1], (len(WALLS), 1))
        h5["wall_stress/map_up_range"] = np.tile([0.0, 0.05], (len(WALLS), 1))
        h5["wall_stress/map_origin"] = origin
        h5["wall_stress/map_up_axis"] = up
        for index, t in enumerate([0.65, 0.7, 0.8]):
            g = h5.create_group(f"snapshots/{index:06d}")
            g.attrs["time"] = t
            position = np.array([[-0.048, 0.0, 0.06], [0.048, 0.01, 0.07], [0.0, 0.0, 0.065], [0.005, -0.005, 0.06],
                                 [0.0, 0.0, 0.2]])
            velocity = np.array([[0, 0, -0.5], [0, 0, -0.5], [0, 0, -1.0], [0, 0, -1.0], [0, 0, -3.0]])
            g["position"] = position
            g["velocity"] = velocity
            g["radius"] = np.full(len(position), RADIUS)
            g["material"] = np.zeros(len(position), dtype=np.int32)


class HopperStudy(unittest.TestCase):
    def test_measures_rate_transition_pressures_and_flow_pattern(self):
        with tempfile.TemporaryDirectory() as work:
            path = os.path.join(work, "hopper.h5")
            write_file(path)
            r = hs.measure(30.0, path)
        self.assertAlmostEqual(r["rate"], 2.0, places=9)
        self.assertAlmostEqual(r["bin_fill"], 100.0, places=9)
        self.assertAlmostEqual(r["bin_dis"], 150.0, places=9)
        self.assertAlmostEqual(r["hopper_fill"], 200.0, places=9)
        self.assertAlmostEqual(r["hopper_dis"], 300.0, places=9)
        self.assertAlmostEqual(r["mfi"], 0.5, places=12)
        self.assertEqual(r["snapshots"], 3)
        self.assertIn("| 30° | 2.000 | 100 / 150 | 1.50 | 200 / 300 | 1.50 | 0.50 |", hs.table([r]))


if __name__ == "__main__":
    unittest.main()
