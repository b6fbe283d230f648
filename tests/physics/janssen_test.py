#!/usr/bin/python3
"""Janssen's law in a poured silo (Janssen 1895; Nedderman 1992, ch. 3): the wall pressure saturates at
p_J = rho_b g (A/U) / mu_w, and its profile follows Janssen's curve with a fitted K.

Runs tests/physics/janssen.toml (a flat-bottomed 0.04 m square silo, filled by pouring, then a sinking
floor that mobilizes the wall friction as Janssen assumes; the scene's comments say why) with seeds 7
and 8: two packings. Each run is measured the way tools/plot-janssen measures it (its functions are
used, and the tool itself is run on each file): the wall-pressure profile is the mean over the last
0.3 s of the run, in 4 cm bins; A/U from the bin walls; rho_b, the surface and the mean diameter d
from the last snapshot; mu_w from /contacts. p_J uses the measured rho_b. z0 = (A/U)/(mu_w K).

- Saturated pressure: the mean measured pressure over the bins lying wholly deeper than 3 z0 below the
  surface and wholly more than one silo width above the floor (the floor's constraint reaches about
  that far up). It must agree with p_J within 15 %, in each run and in the mean of the runs.
- Profile: Janssen's curve (saturating at p_J) is fitted for K by least squares to the mean profile of
  the runs, over plot-janssen's bins (wholly deeper than 2 d below the surface: the top layer is
  left out). Every one of those bins, down to the floor, must lie within 10 % of the curve. (The
  floor's constraint lowers the pressure in the bin at the floor, to 0.89-0.98 of the curve in single
  packings.)
Why two packings: in a silo 10 beads wide the pressure of a 4 cm bin scatters by about 5 % from one
packing to the next (force chains frozen into the sliding bed). Of six single runs, one had a bin 11 %
off the curve (the others 5-9 %); the mean of two stayed within 8 % in every pair tried (6.9 % for
seeds 7 and 8 in the current build: the figures move with the compiler's rounding, as the packings
are chaotic), and each run's saturated pressure within 7 % of p_J.

usage: janssen_test.py SILODEM
"""
import importlib.machinery
import importlib.util
import os
import re
import subprocess
import sys
import tempfile
import time
import warnings

sys.dont_write_bytecode = True  # keep tools/ free of __pycache__
here = os.path.dirname(os.path.abspath(__file__))
tools = os.path.normpath(os.path.join(here, "..", "..", "tools"))
sys.path.insert(0, tools)
import silodem_tools as st  # noqa: E402

import h5py  # noqa: E402
import numpy as np  # noqa: E402

SEEDS = (7, 8)
AVERAGE = 0.3          # s: the profile is the mean over the last 0.3 s of the run (the sinking floor)
GRAVITY = 9.81         # m/s², the scene's
PARTICLES = 5500       # the scene pours this many; none may be lost
SATURATED_TOLERANCE = 0.15
PROFILE_TOLERANCE = 0.10


def load_plot_janssen():
    path = os.path.join(tools, "plot-janssen")
    loader = importlib.machinery.SourceFileLoader("plot_janssen", path)
    spec = importlib.util.spec_from_loader("plot_janssen", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


pj = load_plot_janssen()


class Run:
    """One output file, measured as plot-janssen measures it."""

    def __init__(self, path):
        with h5py.File(path, "r") as h5:
            rows, target = pj.averaged_rows(h5, None, AVERAGE)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                self.pressure = np.nanmean(np.asarray(h5["series/silo_wall_pressure"][rows, :], dtype=float), axis=0)
                self.shear = np.nanmean(np.asarray(h5["series/silo_wall_shear"][rows, :], dtype=float), axis=0)
            self.edges = np.asarray(h5["wall_stress/bin_edges"][()], dtype=float)
            self.time = target
            particles = st.nearest_snapshot(h5, target)
            self.count = particles.count
            self.removed = int(h5["series/removed_count"][-1])
            self.walls, self.box, self.diameter, self.surface, density = st.bin_measurements(h5, particles)
            self.density = density.value
            in_bin = self.box.contains_xy(particles.position)
            self.mu_wall, _ = st.wall_friction(h5, np.unique(particles.material[in_bin]), self.walls)


class Fit:
    """Janssen's curve fitted for K to a profile, as plot-janssen fits it, and the test's bin sets."""

    def __init__(self, pressure, edges, box, surface, diameter, density, mu_wall):
        self.pressure, self.box, self.surface = pressure, box, surface
        self.lower, self.upper = edges[:-1], edges[1:]
        self.hydraulic_radius = box.hydraulic_radius
        self.saturated = density * GRAVITY * self.hydraulic_radius / mu_wall
        tol = 1e-9 * (box.zmax - box.zmin)
        self.fitted = (np.isfinite(pressure) & (self.upper <= surface - 2.0 * diameter + tol) &
                       (self.lower >= box.zmin - tol) & (self.upper <= box.zmax + tol))
        if np.count_nonzero(self.fitted) < 2:
            raise AssertionError(f"only {np.count_nonzero(self.fitted)} bins below the top layer: cannot fit K")
        wall_lower, wall_upper = np.maximum(self.lower, box.zmin), np.minimum(self.upper, box.zmax)

        def model(k):
            return pj.janssen_bin_mean(k, wall_lower, wall_upper, surface, self.saturated, self.hydraulic_radius,
                                       mu_wall)

        self.k, at_edge = pj.fit_k(pressure[self.fitted], lambda k: pressure[self.fitted] - model(k)[self.fitted])
        if at_edge:
            raise AssertionError(f"K = {self.k:.4g} at the edge of plot-janssen's search range")
        self.curve = model(self.k)
        self.z0 = self.hydraulic_radius / (mu_wall * self.k)
        floor_zone = box.zmin + min(box.side_x, box.side_y) - tol
        self.above_floor_zone = self.lower >= floor_zone
        self.deep = (surface - self.upper >= 3.0 * self.z0 - tol) & self.above_floor_zone & np.isfinite(pressure)
        self.judged = self.fitted

    def saturated_ratio(self):
        if not np.any(self.deep):
            raise AssertionError(f"no bin lies deeper than 3 z0 = {3 * self.z0:.3g} m below the surface "
                                 "and more than a silo width above the floor")
        return float(np.mean(self.pressure[self.deep])) / self.saturated


def run_scene(silodem, work, seed):
    with open(os.path.join(here, "janssen.toml")) as f:
        text, replaced = re.subn(r"(?m)^seed = 7\b", f"seed = {seed}", f.read())
    if replaced != 1:
        raise AssertionError("janssen.toml: expected one line 'seed = 7'")
    directory = os.path.join(work, f"seed{seed}")
    os.makedirs(directory)
    with open(os.path.join(directory, "janssen.toml"), "w") as f:
        f.write(text)
    start = time.monotonic()
    subprocess.run([os.path.abspath(silodem), "run", "janssen.toml", "--quiet"], cwd=directory, check=True)
    print(f"seed {seed}: ran in {time.monotonic() - start:.0f} s")
    output = os.path.join(directory, "janssen.h5")
    report = subprocess.run(["/usr/bin/python3", os.path.join(tools, "plot-janssen"), output,
                             "--average", str(AVERAGE)], check=True, capture_output=True, text=True)
    print(report.stdout, end="")
    return Run(output)


def main(silodem):
    failures = []
    with tempfile.TemporaryDirectory() as work:
        runs = [run_scene(silodem, work, seed) for seed in SEEDS]
    for seed, run in zip(SEEDS, runs):
        if run.count != PARTICLES or run.removed != 0:
            failures.append(f"seed {seed}: {run.count} particles in the silo, {run.removed} removed: "
                            f"expected all {PARTICLES} poured and none lost")
        fit = Fit(run.pressure, run.edges, run.box, run.surface, run.diameter, run.density, run.mu_wall)
        ratio = fit.saturated_ratio()
        print(f"seed {seed}: rho_b = {run.density:.5g} kg/m^3, surface z = {run.surface:.4f} m, K = {fit.k:.3f}, "
              f"z0 = {fit.z0:.4f} m, p_sat = {ratio:.3f} p_J over {np.count_nonzero(fit.deep)} bins")
        if abs(ratio - 1.0) > SATURATED_TOLERANCE:
            failures.append(f"seed {seed}: the saturated pressure is {ratio:.3f} of Janssen's, "
                            f"off by more than {100 * SATURATED_TOLERANCE:.0f} %")

    first = runs[0]
    if any(not np.array_equal(run.edges, first.edges) or run.mu_wall != first.mu_wall for run in runs):
        raise AssertionError("the runs differ in their bins or wall friction")
    mean = lambda values: float(np.mean(values))
    fit = Fit(np.mean([run.pressure for run in runs], axis=0), first.edges, first.box,
              mean([run.surface for run in runs]), mean([run.diameter for run in runs]),
              mean([run.density for run in runs]), first.mu_wall)
    shear_ratio = np.mean([run.shear for run in runs], axis=0) / fit.pressure
    ratio = fit.saturated_ratio()
    print(f"mean of {len(runs)} runs: p_J = rho_b g (A/U)/mu_w = {fit.saturated:.4g} Pa (A/U = {fit.hydraulic_radius:.4g} m, "
          f"mu_w = {first.mu_wall:g}), K = {fit.k:.3f}, z0 = {fit.z0:.4f} m, 3 z0 = {3 * fit.z0:.4f} m")
    print("  z (m)          depth (m)      p (Pa)  p/p_J  p/fit  shear/p")
    for b in range(len(fit.pressure)):
        role = "saturated, judged" if fit.deep[b] else "judged" if fit.judged[b] else "top layer, not fitted"
        deviation = f"{fit.pressure[b] / fit.curve[b]:.3f}" if fit.fitted[b] else "  -  "
        print(f"  {fit.lower[b]:.3f}..{fit.upper[b]:.3f}  {fit.surface - fit.upper[b]:.3f}..{fit.surface - fit.lower[b]:.3f}"
              f"  {fit.pressure[b]:7.1f}  {fit.pressure[b] / fit.saturated:.3f}  {deviation}  {shear_ratio[b]:.3f}   {role}")
    print(f"saturated pressure: {ratio:.3f} of Janssen's (tolerance {100 * SATURATED_TOLERANCE:.0f} %)")
    if abs(ratio - 1.0) > SATURATED_TOLERANCE:
        failures.append(f"the mean saturated pressure is {ratio:.3f} of Janssen's, off by more than "
                        f"{100 * SATURATED_TOLERANCE:.0f} %")
    deviation = np.abs(fit.pressure[fit.judged] / fit.curve[fit.judged] - 1.0)
    worst = float(deviation.max()) if deviation.size else float("nan")
    print(f"profile: largest deviation from the fitted curve {100 * worst:.1f} % over {deviation.size} bins "
          f"(tolerance {100 * PROFILE_TOLERANCE:.0f} %)")
    if deviation.size < 2:
        failures.append(f"only {deviation.size} bins to judge the profile by")
    elif worst > PROFILE_TOLERANCE:
        failures.append(f"the profile deviates from Janssen's curve by {100 * worst:.1f} %, more than "
                        f"{100 * PROFILE_TOLERANCE:.0f} %")
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip().splitlines()[-1])
    sys.exit(main(sys.argv[1]))
