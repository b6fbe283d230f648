#!/usr/bin/python3
"""Janssen's law in a poured silo (Janssen 1895; Nedderman 1992, ch. 3): the wall pressure saturates at
p_J = rho_b g (A/U) / mu_w, and its profile follows Janssen's curve with a fitted K; under a surcharge q
it follows sigma_h = K [rho_b g lambda (1 - e^(-z/lambda)) + q e^(-z/lambda)], lambda = (A/U)/(K mu_w),
with the same K.

Runs tests/physics/janssen.toml (a flat-bottomed 0.04 m square silo, filled by pouring, then a floor
lowered by 16 mm that mobilizes the wall friction as Janssen assumes, then a servo lid pressing
about q = 350 Pa and the floor lowered by 16 mm more; the scene's comments say why) with seeds 7 to 10,
four packings, two at a time. Each run is measured the way tools/plot-janssen measures it (its functions
are used, and the tool itself is run on each file): the wall-pressure profile is the mean over the last
0.3 s of each sinking (the first ends when the lid's servo starts), in 3 cm bins; A/U from the bin
walls; rho_b, the surface and the mean diameter d from the nearest snapshot; mu_w from /contacts. p_J
uses the measured rho_b. z0 = (A/U)/(mu_w K).

- Saturated pressure (unloaded): the mean measured pressure over the bins lying wholly deeper than 3 z0
  below the surface and wholly more than one silo width above the floor (the floor's constraint
  reaches about that far up). It must agree with p_J within 15 %, in each run and in the mean of the runs.
- Profile (unloaded): Janssen's curve (saturating at p_J) is fitted for K by least squares to the mean
  profile of the runs, over plot-janssen's bins (wholly deeper than 2 d below the surface: the top layer
  is left out). Every one of those bins, down to the floor, must lie within 10 % of the curve.
- Surcharge: the vertical force balance of each loaded run, lid + weight = floor + wall friction,
  within 1 % over the 0.3 s mean. One K is fitted to both mean profiles at once (the loaded one with
  the lid as its surface and the q the servo measured, over the bins wholly 2 d or more below the lid):
  every bin of both must lie within 10 % of its curve. And the surcharge must show: without its term
  (q = 0, the same K) the loaded profile's worst bin must be off by more than twice that.
Why four packings: in a silo 10 beads wide the pressure of a 4 cm bin scatters by about 5 % from one
packing to the next (force chains frozen into the sliding bed), of a 3 cm bin more: in 4 cm bins single
runs came within 2-9 % of the curve, the mean of seeds 7 and 8 within 4 %; in 3 cm bins the mean of the
two came within 6.5 % unloaded and 7.2 % under the lid, and a change of rounding alone (the packings are
chaotic) moved the latter to 13.1 % once and to 8.0 % another time: the mean of two packings was a
rounding away from failing. Four make the scatter of the mean √2 smaller (seeds 7 to 10, 2026-12-18:
2.6 % unloaded, 7.4 % under the lid).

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

SEEDS = (7, 8, 9, 10)
AT_ONCE = 2           # runs side by side: one core each
AVERAGE = 0.3          # s: the profile is the mean over the last 0.3 s of the run (the sinking floor)
GRAVITY = 9.81         # m/s², the scene's
PARTICLES = 5500       # the scene pours this many; none may be lost
SATURATED_TOLERANCE = 0.15
PROFILE_TOLERANCE = 0.10
BALANCE_TOLERANCE = 0.01  # lid + weight = floor + wall friction, over the 0.3 s mean (the bed barely accelerates)


def load_plot_janssen():
    path = os.path.join(tools, "plot-janssen")
    loader = importlib.machinery.SourceFileLoader("plot_janssen", path)
    spec = importlib.util.spec_from_loader("plot_janssen", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


pj = load_plot_janssen()


def press_time(h5):
    """The time the lid's servo starts: the end of the first sinking (the first row with a target, less
    one row)."""
    target = np.asarray(h5["series/servo_target"][:, 0], dtype=float)
    times = np.asarray(h5["series/time"][()], dtype=float)
    first = int(np.argmax(target > 0.0))
    if target[first] <= 0.0:
        raise AssertionError(f"{h5.filename}: the lid's servo never started")
    return float(times[first - 1])


class Run:
    """One output file, measured as plot-janssen measures it, over the AVERAGE s before `time` (None:
    the end of the run)."""

    def __init__(self, path, time=None):
        with h5py.File(path, "r") as h5:
            rows, target = pj.averaged_rows(h5, time, AVERAGE)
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
            names = [n.decode() for n in h5["walls/name"][()]]
            lid, floor = names.index("lid"), names.index("sink_floor")
            initial_lid = float(np.nanmean(h5["walls/vertices"][lid, :, 2]))
            displacement = np.asarray(h5["series/wall_displacement"][rows, lid, 2], dtype=float)
            self.lid = initial_lid + float(np.mean(displacement))  # the loaded bed's surface
            force = np.asarray(h5["series/wall_force"][rows, :, 2], dtype=float)
            self.surcharge = float(np.mean(h5["series/servo_force"][rows, 0])) / self.box.area  # q, Pa
            # Vertical force balance over the window, N: lid + weight against floor + wall friction.
            weight = float(np.sum(particles.mass)) * GRAVITY
            self.pressing = float(np.mean(force[:, lid])) + weight
            self.carried = -float(np.mean(force[:, floor])) - float(np.mean(force[:, self.walls].sum(axis=1)))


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


def surcharge_bin_mean(k, lower, upper, surface, saturated, hydraulic_radius, mu_wall, q):
    """Janssen's pressure under a surcharge q, K [rho_b g lambda (1 - e^(-z/lambda)) + q e^(-z/lambda)]
    with K rho_b g lambda = saturated, averaged over heights [lower, upper]; 0 above the surface."""
    c = mu_wall * k / hydraulic_radius  # 1/lambda
    d1 = np.maximum(surface - upper, 0.0)
    d2 = np.maximum(surface - lower, 0.0)
    decay = (np.exp(-c * d1) - np.exp(-c * d2)) / c
    return (saturated * ((d2 - d1) - decay) + k * q * decay) / (upper - lower)


def start_scene(silodem, work, seed):
    with open(os.path.join(here, "janssen.toml")) as f:
        text, replaced = re.subn(r"(?m)^seed = 7\b", f"seed = {seed}", f.read())
    if replaced != 1:
        raise AssertionError("janssen.toml: expected one line 'seed = 7'")
    directory = os.path.join(work, f"seed{seed}")
    os.makedirs(directory)
    with open(os.path.join(directory, "janssen.toml"), "w") as f:
        f.write(text)
    process = subprocess.Popen([os.path.abspath(silodem), "run", "janssen.toml", "--quiet"], cwd=directory)
    return process, os.path.join(directory, "janssen.h5")


def measure(output):
    """The unloaded run (the end of the first sinking) and the loaded one (the end of the run)."""
    with h5py.File(output, "r") as h5:
        pressed = press_time(h5)
    report = subprocess.run(["/usr/bin/python3", os.path.join(tools, "plot-janssen"), output, "--time", str(pressed),
                             "--average", str(AVERAGE)], check=True, capture_output=True, text=True)
    print(report.stdout, end="")
    return Run(output, pressed), Run(output)


def main(silodem):
    with tempfile.TemporaryDirectory() as work:
        start = time.monotonic()
        outputs = []
        for first in range(0, len(SEEDS), AT_ONCE):
            started = [start_scene(silodem, work, seed) for seed in SEEDS[first:first + AT_ONCE]]
            for process, output in started:
                if process.wait() != 0:
                    raise AssertionError(f"silodem exited with {process.returncode}")
                outputs.append(output)
        print(f"seeds {SEEDS}: ran in {time.monotonic() - start:.0f} s")
        return judge(outputs)


def judge(outputs):
    """The checks in the header, on the output files of SEEDS."""
    failures = []
    measured = [measure(output) for output in outputs]
    runs = [unloaded for unloaded, _ in measured]
    loaded = [under_lid for _, under_lid in measured]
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
    failures += check_surcharge(runs, loaded, fit)
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


def check_surcharge(runs, loaded, unloaded_fit):
    """One K for the unloaded and the loaded mean profiles, each bin within PROFILE_TOLERANCE of its
    curve, and the surcharge visible; the force balance of each loaded run within BALANCE_TOLERANCE."""
    failures = []
    for seed, run in zip(SEEDS, loaded):
        balance = run.pressing / run.carried - 1.0
        print(f"seed {seed} under the lid: q = {run.surcharge:.1f} Pa, lid at z = {run.lid:.4f} m; lid + weight = "
              f"{run.pressing:.4f} N, floor + wall friction = {run.carried:.4f} N ({100 * balance:+.2f} %)")
        if abs(balance) > BALANCE_TOLERANCE:
            failures.append(f"seed {seed}: lid + weight and floor + wall friction differ by {100 * balance:.2f} %, "
                            f"more than {100 * BALANCE_TOLERANCE:.0f} %")
    mean = lambda values: float(np.mean(values))
    first = loaded[0]
    pressure = np.mean([run.pressure for run in loaded], axis=0)
    lid, q = mean([run.lid for run in loaded]), mean([run.surcharge for run in loaded])
    diameter, density = mean([run.diameter for run in loaded]), mean([run.density for run in loaded])
    lower, upper = first.edges[:-1], first.edges[1:]
    saturated = density * GRAVITY * first.box.hydraulic_radius / first.mu_wall
    judged = np.isfinite(pressure) & (upper <= lid - 2.0 * diameter)  # as for the unloaded: below the top layer
    u = unloaded_fit

    def models(k):
        free = pj.janssen_bin_mean(k, np.maximum(u.lower, u.box.zmin), np.minimum(u.upper, u.box.zmax), u.surface,
                                   u.saturated, u.hydraulic_radius, first.mu_wall)
        under = surcharge_bin_mean(k, lower, upper, lid, saturated, first.box.hydraulic_radius, first.mu_wall, q)
        return free, under

    measured = np.concatenate([u.pressure[u.judged], pressure[judged]])

    def residual(k):
        free, under = models(k)
        return measured - np.concatenate([free[u.judged], under[judged]])

    k, at_edge = pj.fit_k(measured, residual)
    if at_edge:
        failures.append(f"the joint K = {k:.4g} lies at the edge of plot-janssen's search range")
    free, under = models(k)
    print(f"surcharge: one K = {k:.3f} for both profiles (unloaded alone: {u.k:.3f}); q = {q:.1f} Pa, K q = "
          f"{k * q:.1f} Pa against the saturated {saturated:.1f} Pa")
    print("  z (m)          depth under lid (m)  p (Pa)   curve   p/curve")
    for b in range(len(pressure)):
        if judged[b]:
            print(f"  {lower[b]:.3f}..{upper[b]:.3f}  {max(lid - upper[b], 0):.3f}..{lid - lower[b]:.3f}"
                  f"          {pressure[b]:7.1f}  {under[b]:7.1f}  {pressure[b] / under[b]:.3f}")
    deviation = np.abs(measured / np.concatenate([free[u.judged], under[judged]]) - 1.0)
    worst = float(deviation.max())
    print(f"surcharge: largest deviation from the jointly fitted curves {100 * worst:.1f} % over {deviation.size} bins "
          f"(tolerance {100 * PROFILE_TOLERANCE:.0f} %)")
    if worst > PROFILE_TOLERANCE:
        failures.append(f"with one K = {k:.3f} the profiles deviate from Janssen's curves by {100 * worst:.1f} %, "
                        f"more than {100 * PROFILE_TOLERANCE:.0f} %")
    # The check must see the surcharge: the same K without q's term misses the loaded bins near the lid.
    unloaded_curve = surcharge_bin_mean(k, lower, upper, lid, saturated, first.box.hydraulic_radius, first.mu_wall, 0.0)
    without = float(np.max(np.abs(pressure[judged] / unloaded_curve[judged] - 1.0)))
    print(f"surcharge: without q's term the loaded profile would be off by {100 * without:.1f} % "
          f"(must exceed {200 * PROFILE_TOLERANCE:.0f} %)")
    if without <= 2.0 * PROFILE_TOLERANCE:
        failures.append(f"the surcharge does not show: the loaded profile is within {100 * without:.1f} % of "
                        f"the curve without it")
    return failures


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip().splitlines()[-1])
    sys.exit(main(sys.argv[1]))
