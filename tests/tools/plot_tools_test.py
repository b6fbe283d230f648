#!/usr/bin/python3
"""tools/plot-janssen and tools/plot-discharge on synthetic output files (layout: docs/output-format.md)
whose answers are known by construction:
- a bin 0.2 m x 0.1 m filled with a simple cubic lattice of spheres, so rho_b = rho_p (4/3 pi r^3)/s^3;
- a wall-pressure profile that is Janssen's (validation.md) with K = 0.45 and mu_w = 0.4, averaged over
  each height bin by quadrature (independent of the tool's closed form);
- a removed_mass ramp of known slope, quantised to whole particles, with a start-up transient and a
  stray particle lost early.
Tolerances: K within 1 %, rho_b within 2 %, the slope within 1 %. (The fitted K moves about 2.5 times
as much as rho_b's error: with a coarser lattice the layering alone costs half the K tolerance.)
"""
import math
import os
import re
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

TOOLS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools")

GRAVITY = 9.81
PARTICLE_DENSITY = 2500.0     # kg/m³
RADIUS, SPACING = 0.002, 0.005  # m: the lattice; fine enough that its layering biases rho_b by only 0.1 %
BIN = (-0.1, 0.1, -0.05, 0.05, 0.1, 0.9)  # x, y, z ranges of the bin walls (m)
LAYERS = 120
SURFACE = BIN[4] + (LAYERS - 0.5) * SPACING + RADIUS  # the top layer's z + r
BULK_DENSITY = PARTICLE_DENSITY * (4.0 / 3.0) * math.pi * RADIUS**3 / SPACING**3
K_TRUE, MU_WALL = 0.45, 0.4
BIN_EDGES = np.linspace(0.1, 0.8, 36)  # 0.02 m bins, the top ones above the bed
FLOW_RATE, DISCHARGED = 0.5, 0.4       # kg/s, kg
OUTLET = (-0.025, 0.025, -0.01, 0.01)  # 0.05 m x 0.02 m at z = 0


def lattice():
    x = BIN[0] + (np.arange(40) + 0.5) * SPACING
    y = BIN[2] + (np.arange(20) + 0.5) * SPACING
    z = BIN[4] + (np.arange(LAYERS) + 0.5) * SPACING
    return np.stack(np.meshgrid(x, y, z, indexing="ij"), axis=-1).reshape(-1, 3)


def quad(x0, x1, y0, y1, z0, z1, vertical_in_x):
    if vertical_in_x:  # a wall at x = x0 spanning y and z
        return [[x0, y0, z0], [x0, y1, z0], [x0, y1, z1], [x0, y0, z1]]
    return [[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]]


def write_header(h5, with_bin_walls=True):
    h5.attrs["format"] = np.bytes_("silodem")
    h5.attrs["format_version"] = np.int32(1)
    h5["materials/name"] = np.array([b"beads", b"steel"], dtype="S5")
    h5["materials/density"] = np.array([PARTICLE_DENSITY, 7800.0])
    x0, x1, y0, y1, z0, z1 = BIN
    walls = {}
    if with_bin_walls:
        walls = {"bin_x0": quad(x0, x0, y0, y1, z0, z1, True), "bin_x1": quad(x1, x1, y0, y1, z0, z1, True),
                 "bin_y0": quad(x0, x1, y0, y0, z0, z1, False), "bin_y1": quad(x0, x1, y1, y1, z0, z1, False)}
    walls["hopper_x0"] = [[x0, y0, z0], [x0, y1, z0], [OUTLET[0], OUTLET[3], 0.0], [math.nan] * 3]
    ox0, ox1, oy0, oy1 = OUTLET
    walls["outlet"] = [[ox0, oy0, 0.0], [ox1, oy0, 0.0], [ox1, oy1, 0.0], [ox0, oy1, 0.0]]
    h5["walls/name"] = np.array([name.encode() for name in walls], dtype="S9")
    h5["walls/vertices"] = np.array([v if len(v) == 4 else v + [[math.nan] * 3] for v in walls.values()])
    h5["walls/material"] = np.ones(len(walls), dtype=np.int32)
    h5["contacts/between"] = np.array([[0, 0], [0, 1]], dtype=np.int32)
    h5["contacts/friction"] = np.array([0.5, MU_WALL])
    return len(walls)


def write_snapshot(h5, index, time, position):
    group = h5.create_group(f"snapshots/{index:06d}")
    group.attrs["time"] = float(time)
    group.attrs["step"] = np.int64(round(time / 1e-5))
    n = len(position)
    group["id"] = np.arange(n, dtype=np.uint64)
    group["position"] = np.asarray(position, dtype=float).reshape(n, 3)
    group["velocity"] = np.zeros((n, 3))
    group["angular_velocity"] = np.zeros((n, 3))
    group["radius"] = np.full(n, RADIUS)
    group["material"] = np.zeros(n, dtype=np.int32)


def janssen_bin_means(k):
    """Janssen's pressure averaged over each bin by the midpoint rule; 0 above the surface."""
    hydraulic_radius = (0.2 * 0.1) / (2 * (0.2 + 0.1))
    saturated = BULK_DENSITY * GRAVITY * hydraulic_radius / MU_WALL
    means = []
    for lower, upper in zip(BIN_EDGES[:-1], BIN_EDGES[1:]):
        z = lower + (np.arange(2000) + 0.5) * (upper - lower) / 2000
        depth = np.maximum(SURFACE - z, 0.0)
        means.append(np.mean(saturated * (1.0 - np.exp(-MU_WALL * k * depth / hydraulic_radius))))
    return np.array(means)


def write_janssen_file(path):
    with h5py.File(path, "w") as h5:
        walls = write_header(h5)
        write_snapshot(h5, 0, 0.0, np.zeros((0, 3)))
        write_snapshot(h5, 1, 0.4, lattice())
        times = np.arange(5) * 0.1
        profile = janssen_bin_means(K_TRUE)
        # Rows 0 and 1 are not in the averaged window; rows 2..4 average to the profile.
        rows = np.array([0.0 * profile, 0.5 * profile, 1.02 * profile, 0.99 * profile, 0.99 * profile])
        bins = len(profile)
        h5["series/time"] = times
        h5["series/step"] = (times / 1e-5).astype(np.int64)
        h5["series/silo_wall_pressure"] = rows
        h5["series/silo_wall_shear"] = MU_WALL * rows
        h5["series/wall_pressure"] = np.repeat(rows[:, None, :], walls, axis=1)
        h5["series/wall_shear"] = MU_WALL * np.repeat(rows[:, None, :], walls, axis=1)
        h5["wall_stress/bin_edges"] = BIN_EDGES
        h5["wall_stress/wall_area"] = np.full((walls, bins), 0.02 * 0.1)
        h5["wall_stress/profile_walls"] = np.arange(4, dtype=np.int32)
        h5["wall_stress"].attrs["window"] = 0.1


def removed_mass(times):
    """FLOW_RATE after a linear start-up of 0.05 s from t = 0.1, until DISCHARGED, in whole particles,
    plus one particle lost at t = 0.05."""
    particle = PARTICLE_DENSITY * (4.0 / 3.0) * math.pi * RADIUS**3
    t = np.maximum(times - 0.1, 0.0)
    ramp = 0.05
    flowing = np.where(t < ramp, 0.5 * FLOW_RATE * t**2 / ramp, FLOW_RATE * (t - 0.5 * ramp))
    mass = np.floor(np.minimum(flowing, DISCHARGED) / particle) * particle
    return mass + np.where(times >= 0.05, particle, 0.0)


def write_discharge_file(path, with_bin_walls=True, with_removed_mass=True, levelling=0.0):
    """levelling: kg taken at t = 0.08 s in one row, as a remove stage levelling the fill would."""
    with h5py.File(path, "w") as h5:
        walls = write_header(h5, with_bin_walls)
        write_snapshot(h5, 0, 0.0, lattice())
        write_snapshot(h5, 1, 0.5, lattice()[:5000])
        times = np.linspace(0.0, 1.2, 1201)
        h5["series/time"] = times
        h5["series/step"] = (times / 1e-5).astype(np.int64)
        h5["series/removed_count"] = np.zeros(len(times), dtype=np.int64)
        h5["series/wall_force"] = np.zeros((len(times), walls, 3))
        if with_removed_mass:
            h5["series/removed_mass"] = removed_mass(times) + np.where(times >= 0.08, levelling, 0.0)


def run_tool(tool, *args):
    return subprocess.run([os.path.join(TOOLS, tool), *map(str, args)], capture_output=True, text=True, timeout=60)


def value(output, label):
    found = re.search(rf"^{re.escape(label)}:\D*?(-?\d[0-9.]*(?:[eE][-+]?\d+)?)", output, re.MULTILINE)
    assert found, f"no line '{label}:' in\n{output}"
    return float(found.group(1))


def assert_png(test, path):
    test.assertTrue(os.path.isfile(path), path)
    with open(path, "rb") as f:
        test.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", path)


class PlotToolsTest(unittest.TestCase):
    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()
        self.dir = self.folder.name

    def tearDown(self):
        self.folder.cleanup()

    def test_janssen_recovers_k_and_bulk_density(self):
        path = os.path.join(self.dir, "silo.h5")
        write_janssen_file(path)
        result = run_tool("plot-janssen", path, "--time", 0.4, "--average", 0.25)
        self.assertEqual(result.returncode, 0, result.stderr)
        out = result.stdout
        self.assertAlmostEqual(value(out, "fitted K") / K_TRUE, 1.0, delta=0.01, msg=out)
        self.assertAlmostEqual(value(out, "bulk density") / BULK_DENSITY, 1.0, delta=0.02, msg=out)
        self.assertAlmostEqual(value(out, "wall friction"), MU_WALL, places=12, msg=out)
        self.assertAlmostEqual(value(out, "surface z"), SURFACE, delta=1e-9, msg=out)
        self.assertIn("A/U = 0.0333333 m", out)
        assert_png(self, os.path.join(self.dir, "silo-wall-pressure.png"))

    def test_janssen_mu_wall_option_and_output_path(self):
        path = os.path.join(self.dir, "silo.h5")
        write_janssen_file(path)
        png = os.path.join(self.dir, "elsewhere.png")
        result = run_tool("plot-janssen", path, "--mu-wall", 0.4, "-o", png)  # the last row alone
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("(--mu-wall)", result.stdout)
        # The last row is 0.99 of the profile: K stays close (the fit trades depth against level).
        self.assertAlmostEqual(value(result.stdout, "fitted K") / K_TRUE, 1.0, delta=0.1)
        assert_png(self, png)

    def test_janssen_fails_clearly_without_the_wall_stress_profile(self):
        path = os.path.join(self.dir, "plain.h5")
        write_discharge_file(path)
        result = run_tool("plot-janssen", path)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("silo_wall_pressure", result.stderr)
        self.assertIn("[output.wall_stress]", result.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "plain-wall-pressure.png")))

    def test_discharge_recovers_the_flow_rate(self):
        path = os.path.join(self.dir, "discharge.h5")
        write_discharge_file(path)
        result = run_tool("plot-discharge", path)
        self.assertEqual(result.returncode, 0, result.stderr)
        out = result.stdout
        self.assertAlmostEqual(value(out, "W measured") / FLOW_RATE, 1.0, delta=0.01, msg=out)
        rho_b = value(out, "bulk density")
        self.assertAlmostEqual(rho_b / BULK_DENSITY, 1.0, delta=0.02, msg=out)
        d = 2 * RADIUS
        beverloo = 1.03 * rho_b * math.sqrt(GRAVITY) * (0.05 - 1.4 * d) * (0.02 - 1.4 * d) ** 1.5
        self.assertAlmostEqual(value(out, "W Beverloo") / beverloo, 1.0, delta=1e-5, msg=out)
        self.assertAlmostEqual(value(out, "ratio measured/Beverloo"), value(out, "W measured") / beverloo, delta=1e-3)
        assert_png(self, os.path.join(self.dir, "discharge-discharge.png"))

    def test_discharge_through_a_flow_sensor_over_a_hopper(self):
        # The sensor's mass is taken over the domain's removed mass (half of it here, so the two differ);
        # the hopper wall (36.87 deg from the vertical) with alpha = 45 deg: Rose & Tanaka's
        # F = (tan 36.87 tan 45)^-0.35 = 0.75^-0.35.
        path = os.path.join(self.dir, "sensor.h5")
        write_discharge_file(path)
        with h5py.File(path, "a") as h5:
            h5["sensors/name"] = np.array([b"outlet"], dtype="S6")
            h5["series/sensor_total_mass"] = 0.5 * h5["series/removed_mass"][()][:, None]
        result = run_tool("plot-discharge", path, "--stagnant-angle", 45)
        self.assertEqual(result.returncode, 0, result.stderr)
        out = result.stdout
        self.assertIn("discharged mass: flow sensor 'outlet'", out)
        self.assertAlmostEqual(value(out, "W measured") / (0.5 * FLOW_RATE), 1.0, delta=0.01, msg=out)
        rho_b, d = value(out, "bulk density"), 2 * RADIUS
        flat = 1.03 * rho_b * math.sqrt(GRAVITY) * (0.05 - 1.4 * d) * (0.02 - 1.4 * d) ** 1.5
        self.assertAlmostEqual(value(out, "W Beverloo") / (flat * 0.75 ** -0.35), 1.0, delta=1e-4, msg=out)
        self.assertIn("Rose & Tanaka's hopper factor 1.106", out)
        result = run_tool("plot-discharge", path, "--sensor", "gate")
        self.assertEqual(result.returncode, 2)
        self.assertIn("no flow sensor named 'gate' (sensors: outlet)", result.stderr)

    def test_discharge_warns_of_a_remove_stage_and_start_time_skips_it(self):
        path = os.path.join(self.dir, "levelled.h5")
        write_discharge_file(path, levelling=0.3)
        result = run_tool("plot-discharge", path)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("WARNING", result.stderr)
        self.assertIn("--start-time", result.stderr)
        result = run_tool("plot-discharge", path, "--start-time", 0.09)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertNotIn("WARNING", result.stderr)
        self.assertAlmostEqual(value(result.stdout, "W measured") / FLOW_RATE, 1.0, delta=0.01)
        # The onset (1 % discharged) falls in the start-up after the levelling: t = 0.1 + sqrt(2 * 0.004 * 0.05 / 0.5).
        self.assertAlmostEqual(value(result.stdout, "discharge"), 0.128, delta=0.002)

    def test_discharge_circular_orifice_with_given_bulk_density(self):
        path = os.path.join(self.dir, "nobin.h5")
        write_discharge_file(path, with_bin_walls=False)
        png = os.path.join(self.dir, "circle.png")
        result = run_tool("plot-discharge", path, "--orifice-diameter", 0.04, "--bulk-density", 600, "-o", png)
        self.assertEqual(result.returncode, 0, result.stderr)
        beverloo = 0.58 * 600 * math.sqrt(GRAVITY) * (0.04 - 1.5 * 2 * RADIUS) ** 2.5
        self.assertAlmostEqual(value(result.stdout, "W Beverloo") / beverloo, 1.0, delta=1e-5)
        assert_png(self, png)

    def test_discharge_fails_clearly_without_removed_mass_or_bulk_density(self):
        path = os.path.join(self.dir, "old.h5")
        write_discharge_file(path, with_removed_mass=False)
        result = run_tool("plot-discharge", path)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("removed_mass", result.stderr)
        path = os.path.join(self.dir, "nobin.h5")
        write_discharge_file(path, with_bin_walls=False)
        result = run_tool("plot-discharge", path)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("--bulk-density", result.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv)
