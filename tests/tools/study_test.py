#!/usr/bin/python3
"""tools/study's statistics on settings of known seed values:
- noise(): two settings of 3 packings, a = (1, 2, 3) and b = (4, 4.5, 5): the standard error of the
  difference of means is sqrt(1/3 + 0.25/3) = 0.6455, Student's t for 4 degrees of freedom is 2.776,
  relative to mean(b) = 4.5: a half-width of 0.3982. A profile takes the RMS of the bins' variances.
- error_text(): an error above its half-width is given with it, one below is "within noise".
- order(): fitted only over settings resolved above the noise, and only with at least 3 of them; on
  errors exactly 2 (dt/t_c)^1.5 with no noise it gives p = 1.5, C = 2.
"""
import importlib.machinery
import importlib.util
import math
import os
import sys
import unittest

import numpy as np

sys.dont_write_bytecode = True
TOOL = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "study")
loader = importlib.machinery.SourceFileLoader("study", TOOL)
spec = importlib.util.spec_from_loader("study", loader)
study = importlib.util.module_from_spec(spec)
loader.exec_module(study)


def setting(label, seeds, dt=0.0):
    s = study.Setting(label, [], dt)
    s.seedValues = [{"m": v} for v in seeds]
    s.values = {"m": float(np.mean(seeds, axis=0)) if np.ndim(seeds[0]) == 0 else np.mean(seeds, axis=0)}
    return s


class Noise(unittest.TestCase):
    def test_scalar_half_width(self):
        a, b = setting("a", [1.0, 2.0, 3.0]), setting("b", [4.0, 4.5, 5.0])
        expected = 2.776 * math.sqrt(1.0 / 3 + 0.25 / 3) / 4.5
        self.assertAlmostEqual(study.noise(a, b, "m"), expected, places=12)

    def test_profile_takes_the_rms_of_the_bins(self):
        a = setting("a", [np.array([1.0, 10.0]), np.array([3.0, 10.0])])
        b = setting("b", [np.array([2.0, 20.0]), np.array([2.0, 20.0])])
        # variances (2, 0) over 2 seeds each: mean over bins 0.5; t for 2 degrees of freedom 4.303; mean(b) 11
        self.assertAlmostEqual(study.noise(a, b, "m"), 4.303 * math.sqrt(0.5) / 11.0, places=12)

    def test_one_seed_has_no_noise(self):
        self.assertTrue(math.isnan(study.noise(setting("a", [1.0]), setting("b", [2.0]), "m")))

    def test_error_text(self):
        s = setting("a", [1.0, 2.0])
        s.errors, s.noise = {"m": 0.2}, {"m": 0.05}
        self.assertEqual(study.error_text(s, "m"), "20 % ± 5 %")
        s.noise = {"m": 0.3}
        self.assertEqual(study.error_text(s, "m"), "within noise (±30 %)")


class Order(unittest.TestCase):
    def settings(self, noise):
        tc = 1.0
        ref = setting("t_c/200", [1.0], dt=1 / 200)
        out = [ref]
        for n in (5, 10, 20, 50):
            s = setting(f"t_c/{n}", [1.0], dt=1 / n)
            s.errors = {"m": 2.0 * (1 / n) ** 1.5}
            s.noise = {"m": noise}
            out.append(s)
        return out, ref, tc

    def test_fits_resolved_settings(self):
        settings, ref, tc = self.settings(noise=0.0)
        p, c, n = study.order(settings, ref, "m", tc)
        self.assertAlmostEqual(p, 1.5, places=10)
        self.assertAlmostEqual(c, 2.0, places=10)
        self.assertEqual(n, 4)

    def test_no_order_from_noise(self):
        # noise 0.03: only t_c/5 (0.179) and t_c/10 (0.063) are above it, two points: no fit
        settings, ref, tc = self.settings(noise=0.03)
        p, c, n = study.order(settings, ref, "m", tc)
        self.assertTrue(math.isnan(p) and math.isnan(c))
        self.assertEqual(n, 2)


if __name__ == "__main__":
    unittest.main()
