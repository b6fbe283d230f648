#!/usr/bin/python3
"""tools/plot-design-code: EN 1991-4's hopper formulas against their own defining properties, and the
tool on plot_tools_test's synthetic Janssen file (a bin 0.2 m x 0.1 m whose wall pressure is Janssen's
with K = 0.45, mu_w = 0.4, over a hopper wall).
- EN 1991-4's hopper vertical stress p_v(x) solves the hopper's slice equilibrium dp_v/dx = n p_v / x - gamma (the
  equation it is the solution of) with p_v(0) = 0 and p_v(h_h) = p_vft: checked to 1e-6 by finite
  differences.
- The discharge factor F_e for a vertical (beta = 0), frictionless wall: eps = 0 and
  F_e = (1 + sin phi)/(1 - sin phi), the passive Rankine ratio; to 1e-12.
- The filling factor F_f at tan(beta) = mu_heff is 1 - b/2 = 0.9 exactly.
- Steep or shallow: tan(beta) < (1 - K)/(2 mu_h).
- The tool fits K within 1 % of 0.45 and prints EN's discharge bin pressure as 1.15 x the filling one.
"""
import importlib.machinery
import importlib.util
import math
import os
import re
import subprocess
import sys
import tempfile
import unittest

sys.dont_write_bytecode = True
here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
import plot_tools_test as synthetic  # noqa: E402

import numpy as np  # noqa: E402

TOOL = os.path.join(here, "..", "..", "tools", "plot-design-code")


def load_tool():
    loader = importlib.machinery.SourceFileLoader("plot_design_code", TOOL)
    spec = importlib.util.spec_from_loader("plot_design_code", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


dc = load_tool()


class Formulas(unittest.TestCase):
    def test_vertical_stress_solves_the_slice_equilibrium(self):
        h, n, gamma, p_top = 0.08, 2.7, 14000.0, 900.0
        self.assertAlmostEqual(float(dc.vertical_stress(0.0, h, n, gamma, p_top)), 0.0, places=12)
        self.assertAlmostEqual(float(dc.vertical_stress(h, h, n, gamma, p_top)), p_top, places=9)
        for x in np.linspace(0.01, 0.07, 7):
            step = 1e-6 * h
            slope = (dc.vertical_stress(x + step, h, n, gamma, p_top) - dc.vertical_stress(x - step, h, n, gamma, p_top)) / (2 * step)
            expected = n * dc.vertical_stress(x, h, n, gamma, p_top) / x - gamma
            self.assertLess(abs(slope - expected), 1e-6 * gamma, f"x = {x}")

    def test_discharge_factor_is_rankine_passive_for_a_smooth_vertical_wall(self):
        phi = math.radians(30.0)
        self.assertAlmostEqual(dc.discharge_factor(0.0, 1e-15, phi), (1 + math.sin(phi)) / (1 - math.sin(phi)), places=12)

    def test_filling_factor_and_steepness(self):
        beta = math.atan(0.4)
        self.assertAlmostEqual(dc.filling_factor(beta, 0.4), 1.0 - dc.B_FILLING / 2.0, places=14)
        self.assertTrue(dc.is_steep(math.radians(15), 0.3, 0.5))       # tan 15 = 0.27 < 0.5/0.6 = 0.83
        self.assertFalse(dc.is_steep(math.radians(60), 0.3, 0.5))      # tan 60 = 1.73
        self.assertAlmostEqual(dc.effective_friction(math.radians(60), 0.3, 0.5), 0.5 / (2 * math.tan(math.radians(60))))
        self.assertEqual(dc.effective_friction(math.radians(15), 0.3, 0.5), 0.3)


class Tool(unittest.TestCase):
    def test_on_a_janssen_profile(self):
        with tempfile.TemporaryDirectory() as work:
            path = os.path.join(work, "janssen.h5")
            synthetic.write_janssen_file(path)
            png = os.path.join(work, "code.png")
            done = subprocess.run(["/usr/bin/python3", TOOL, path, "--filling", "0.4", "--average", "0.25",
                                   "--discharge", "0.3,0.4", "-o", png], capture_output=True, text=True)
            self.assertEqual(done.returncode, 0, done.stderr)
            k = float(re.search(r"fitted K = (\S+)", done.stdout).group(1))
            self.assertAlmostEqual(k / synthetic.K_TRUE, 1.0, delta=0.01)
            self.assertIn("hopper: beta =", done.stdout)
            rows = re.findall(r"^  (\S+)\.\.(\S+)  +(\S+) +(\S+) +(\S+) +(\S+)", done.stdout, re.M)
            checked = 0
            for _, _, _, fill, _, discharge in rows:
                if fill != "nan" and discharge != "nan" and float(fill) > 0:
                    self.assertAlmostEqual(float(discharge) / float(fill), dc.C_H, places=3)
                    checked += 1
            self.assertGreater(checked, 3)
            self.assertTrue(os.path.getsize(png) > 10000)


if __name__ == "__main__":
    unittest.main()
