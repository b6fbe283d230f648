"""Reading a silodem output file for the analysis tools (plot-janssen, plot-discharge, plot-wall-loads):
the bin's box from its walls, the bed surface, the bulk density, the mean diameter, the wall friction,
the load maps. One concept, one place: the tools measure these the same way.

Layout: docs/output-format.md. Every function raises ToolError with a message for the user when the
file lacks what it needs; the tools print it and exit 2.
"""
import dataclasses
import math
import os

import h5py
import numpy as np

GRAVITY_DEFAULT = 9.81  # m/s²; the file does not store the scene's gravity

SURFACE_RULE = (
    "bed surface = median, over square columns about 3 mean diameters wide tiling the bin's xy box, "
    "of the highest z + r of the particles whose centres lie in the column (empty columns ignored)")
BULK_DENSITY_RULE = (
    "bulk density = mass of the particles whose centres lie in the bin's xy box, each counted with "
    "the part of its volume between the bed's bottom (the bin bottom, or the lowest particle's bottom "
    "when the bed lies higher, on a floor lowered into the bin) and 2 mean diameters below the surface, "
    "over that slab's volume")


class ToolError(Exception):
    """A problem with the input that the user can fix; the message says what and how."""


def open_output(path):
    if not os.path.exists(path):
        raise ToolError(f"{path}: no such file")
    try:
        return h5py.File(path, "r")
    except OSError as error:
        raise ToolError(f"{path}: not a readable HDF5 file ({error})") from None


def require(h5, names, hint=""):
    missing = [name for name in names if name not in h5]
    if missing:
        raise ToolError(f"{h5.filename}: lacks {', '.join(missing)}" + (f"; {hint}" if hint else ""))


def strings(dataset):
    return [s.decode("utf-8") if isinstance(s, bytes) else str(s) for s in dataset[()]]


# ---- walls -------------------------------------------------------------------------------------------

def wall_names(h5):
    require(h5, ["walls/name"])
    return strings(h5["walls/name"])


def wall_index(h5, name):
    names = wall_names(h5)
    if name not in names:
        raise ToolError(f"{h5.filename}: no wall named '{name}' (walls: {', '.join(names) or 'none'})")
    return names.index(name)


def wall_vertices(h5, wall, time=None):
    """The wall's 3 or 4 vertices (a triangle's NaN 4th row dropped), (k, 3) m: where it was at the start,
    or, given a time and a run with moving walls, in the snapshot nearest it."""
    require(h5, ["walls/vertices"])
    vertices = np.asarray(h5["walls/vertices"][wall], dtype=float)
    if time is not None and "snapshots" in h5 and len(h5["snapshots"]):
        name, _ = min(snapshot_times(h5), key=lambda entry: abs(entry[1] - time))
        if "wall_vertices" in h5["snapshots"][name]:
            vertices = np.asarray(h5["snapshots"][name]["wall_vertices"][wall], dtype=float)
    return vertices[np.all(np.isfinite(vertices), axis=1)]


def profile_walls(h5):
    """The vertical bin walls: /wall_stress/profile_walls when the run wrote it, else the walls the silo
    generator names bin_*."""
    if "wall_stress/profile_walls" in h5:
        walls = [int(w) for w in h5["wall_stress/profile_walls"][()]]
    else:
        walls = [i for i, name in enumerate(wall_names(h5)) if name.startswith("bin_")]
    if not walls:
        raise ToolError(f"{h5.filename}: no profile walls (neither /wall_stress/profile_walls nor walls named bin_*)")
    return walls


@dataclasses.dataclass
class BinBox:
    """The bin's interior: the bounding box of its vertical walls' vertices (m)."""
    xmin: float
    xmax: float
    ymin: float
    ymax: float
    zmin: float  # the bin bottom: the lowest vertex of the profile walls
    zmax: float

    @property
    def side_x(self):
        return self.xmax - self.xmin

    @property
    def side_y(self):
        return self.ymax - self.ymin

    @property
    def area(self):
        return self.side_x * self.side_y

    @property
    def perimeter(self):
        return 2.0 * (self.side_x + self.side_y)

    @property
    def hydraulic_radius(self):  # A/U of Janssen's formula
        return self.area / self.perimeter

    def contains_xy(self, position):
        x, y = position[:, 0], position[:, 1]
        return (x >= self.xmin) & (x <= self.xmax) & (y >= self.ymin) & (y <= self.ymax)


def bin_box(h5, walls):
    vertices = np.concatenate([wall_vertices(h5, w) for w in walls])
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    box = BinBox(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])
    if min(box.side_x, box.side_y, box.zmax - box.zmin) <= 0.0:
        raise ToolError(f"{h5.filename}: the profile walls span no volume (box {lo} .. {hi})")
    return box


# ---- snapshots ---------------------------------------------------------------------------------------

@dataclasses.dataclass
class Particles:
    name: str          # the snapshot group, /snapshots/NNNNNN
    time: float        # s
    position: np.ndarray  # (N, 3) m
    radius: np.ndarray    # (N) m
    material: np.ndarray  # (N) index into /materials
    density: np.ndarray   # (M) kg/m³, or None when the file lacks /materials/density

    @property
    def count(self):
        return len(self.radius)

    @property
    def mass(self):
        if self.density is None:
            raise ToolError("the file lacks /materials/density, needed for particle masses")
        return self.density[self.material] * (4.0 / 3.0) * math.pi * self.radius**3

    def mean_diameter(self):
        if self.count == 0:
            raise ToolError(f"snapshot {self.name} holds no particles")
        return 2.0 * float(np.mean(self.radius))


def snapshot_times(h5):
    """[(group name, time)] in file order."""
    require(h5, ["snapshots"])
    groups = sorted(h5["snapshots"])
    if not groups:
        raise ToolError(f"{h5.filename}: no snapshots")
    return [(name, float(h5["snapshots"][name].attrs["time"])) for name in groups]


def snapshot_counts(h5):
    return {name: h5["snapshots"][name]["radius"].shape[0] for name, _ in snapshot_times(h5)}


def read_particles(h5, name):
    group = h5["snapshots"][name]
    density = np.asarray(h5["materials/density"][()], dtype=float) if "materials/density" in h5 else None
    return Particles(name=f"/snapshots/{name}", time=float(group.attrs["time"]),
                     position=np.asarray(group["position"][()], dtype=float).reshape(-1, 3),
                     radius=np.asarray(group["radius"][()], dtype=float),
                     material=np.asarray(group["material"][()], dtype=np.int64), density=density)


def nearest_snapshot(h5, time):
    name, _ = min(snapshot_times(h5), key=lambda entry: abs(entry[1] - time))
    return read_particles(h5, name)


def settled_snapshot(h5, time):
    """The last snapshot with particles at or before `time` (the bed before it starts to move), else the
    first snapshot with particles."""
    counts = snapshot_counts(h5)
    filled = [(name, t) for name, t in snapshot_times(h5) if counts[name] > 0]
    if not filled:
        raise ToolError(f"{h5.filename}: every snapshot is empty")
    before = [(name, t) for name, t in filled if t <= time]
    return read_particles(h5, (before[-1] if before else filled[0])[0])


# ---- the bed -----------------------------------------------------------------------------------------

def bed_surface(particles, box, mean_diameter):
    """Surface height (m) by SURFACE_RULE: robust against a few particles still falling or bouncing."""
    inside = box.contains_xy(particles.position)
    if not np.any(inside):
        raise ToolError(f"snapshot {particles.name}: no particles inside the bin's xy box")
    position, top = particles.position[inside], particles.position[inside, 2] + particles.radius[inside]
    columns_x = max(1, int(round(box.side_x / (3.0 * mean_diameter))))
    columns_y = max(1, int(round(box.side_y / (3.0 * mean_diameter))))
    ix = np.clip(((position[:, 0] - box.xmin) / box.side_x * columns_x).astype(int), 0, columns_x - 1)
    iy = np.clip(((position[:, 1] - box.ymin) / box.side_y * columns_y).astype(int), 0, columns_y - 1)
    column_top = np.full(columns_x * columns_y, -np.inf)
    np.maximum.at(column_top, ix * columns_y + iy, top)
    return float(np.median(column_top[np.isfinite(column_top)]))


def sphere_volume_below(height, centre_z, radius):
    """Volume (m³) of each sphere below the plane z = height (a spherical cap)."""
    t = np.clip(height - centre_z, -radius, radius)
    return math.pi * (radius + t) ** 2 * (2.0 * radius - t) / 3.0


@dataclasses.dataclass
class BulkDensity:
    value: float   # kg/m³
    mass: float    # kg counted in the slab
    bottom: float  # m
    top: float     # m
    volume: float  # m³


def bulk_density(particles, box, surface, mean_diameter):
    """By BULK_DENSITY_RULE. Counting partial volumes rather than centres keeps a lattice's layering from
    biasing the result by up to a layer's mass."""
    inside = box.contains_xy(particles.position)
    z, r = particles.position[inside, 2], particles.radius[inside]
    bottom, top = box.zmin, surface - 2.0 * mean_diameter
    if len(z) > 0:
        bottom = max(bottom, float(np.min(z - r)))
    if top <= bottom:
        raise ToolError(f"snapshot {particles.name}: the bed surface (z = {surface:.4g} m) is within 2 mean "
                        f"diameters of the bed's bottom (z = {bottom:.4g} m): too shallow to measure a bulk density")
    fraction = (sphere_volume_below(top, z, r) - sphere_volume_below(bottom, z, r)) / ((4.0 / 3.0) * math.pi * r**3)
    mass = float(np.sum(particles.mass[inside] * fraction))
    volume = box.area * (top - bottom)
    return BulkDensity(value=mass / volume, mass=mass, bottom=bottom, top=top, volume=volume)


# ---- contacts ----------------------------------------------------------------------------------------

def wall_friction(h5, particle_materials, walls):
    """Coulomb μ of the contact between the particles' material and the walls' material, from /contacts.
    Returns (μ, description); several pairs are fine when they share one μ."""
    require(h5, ["contacts/between", "contacts/friction", "walls/material"],
            "or give the wall friction with --mu-wall")
    material_names = strings(h5["materials/name"]) if "materials/name" in h5 else []
    name = lambda m: material_names[m] if 0 <= m < len(material_names) else f"material {m}"
    between = np.asarray(h5["contacts/between"][()], dtype=np.int64).reshape(-1, 2)
    friction = np.asarray(h5["contacts/friction"][()], dtype=float)
    wall_materials = sorted({int(h5["walls/material"][w]) for w in walls})
    found = {}
    for p in sorted({int(m) for m in particle_materials}):
        for w in wall_materials:
            rows = [i for i, (a, b) in enumerate(between) if {int(a), int(b)} == {p, w}]
            if not rows:
                raise ToolError(f"{h5.filename}: no contact between {name(p)} and {name(w)} in /contacts; "
                                "give the wall friction with --mu-wall")
            found[f"{name(p)}–{name(w)}"] = float(friction[rows[0]])
    values = sorted(set(found.values()))
    if len(values) != 1:
        raise ToolError(f"{h5.filename}: the particle–wall contacts differ in friction "
                        f"({', '.join(f'{k} {v}' for k, v in found.items())}); choose one with --mu-wall")
    return values[0], "contact " + ", ".join(found)


def bin_measurements(h5, particles):
    """What both tools measure of a filled bin: (walls, box, mean diameter, surface, bulk density)."""
    walls = profile_walls(h5)
    box = bin_box(h5, walls)
    diameter = particles.mean_diameter()
    surface = bed_surface(particles, box, diameter)
    density = bulk_density(particles, box, surface, diameter)
    return walls, box, diameter, surface, density


# ---- discharge -----------------------------------------------------------------------------------

STEADY_FROM, STEADY_TO = 0.2, 0.8  # fractions of the discharged mass bounding the fitted rows
ONSET = 0.01                       # below this fraction the outlet is taken as not yet open


@dataclasses.dataclass
class Discharge:
    rows: np.ndarray  # series rows of the steady part
    onset: int        # the last row before the flow: under ONSET of the discharged mass removed
    start: int        # the first row at or after --start-time
    base: float       # kg removed by then
    mass: float       # kg removed from --start-time to the end
    largest_jump: int  # the row with the largest single-row increase


def steady_discharge(times, removed, start_time):
    """The steady part by the rule in the header. Fractions of the whole discharged mass, not a time
    window, so a stray particle lost early moves neither the onset nor the fitted rows."""
    candidates = np.nonzero(times >= start_time)[0]
    if len(candidates) < 2:
        raise ToolError(f"fewer than 2 series rows at or after t = {start_time:g} s")
    base = removed[candidates[0]]
    mass = removed[-1] - base
    if mass <= 0.0:
        raise ToolError(f"nothing was removed after t = {times[candidates[0]]:g} s: removed_mass stays {base:g} kg")
    fraction = (removed[candidates] - base) / mass
    rows = candidates[(fraction >= STEADY_FROM) & (fraction <= STEADY_TO)]
    if len(rows) < 2 or times[rows[-1]] <= times[rows[0]]:
        raise ToolError(f"only {len(rows)} series row(s) between {STEADY_FROM:.0%} and {STEADY_TO:.0%} of the "
                           "discharged mass: write the series more often ([output] series_every)")
    onset = int(candidates[(candidates < rows[0]) & (fraction <= ONSET)][-1])
    largest_jump = int(candidates[1:][np.argmax(np.diff(removed[candidates]))])
    return Discharge(rows=rows, onset=onset, start=int(candidates[0]), base=base, mass=mass, largest_jump=largest_jump)


# ---- load maps ---------------------------------------------------------------------------------------

class LoadMaps:
    """/series/wall_map_* and /wall_stress/map_* ([output.wall_stress] map = { rows, columns })."""

    def __init__(self, h5):
        require(h5, ["series/wall_map_pressure", "wall_stress/map_area"],
                "the scene's [output.wall_stress] needs map = { rows = R, columns = C }")
        self.names = wall_names(h5)
        self.time = np.asarray(h5["series/time"][()], dtype=float)
        self.pressure = np.asarray(h5["series/wall_map_pressure"][()], dtype=float)  # (T, W, R, C)
        self.shear = np.asarray(h5["series/wall_map_shear"][()], dtype=float)        # (T, W, R, C, 2)
        self.friction_ratio = np.asarray(h5["series/wall_map_friction_ratio"][()], dtype=float)
        self.area = np.asarray(h5["wall_stress/map_area"][()], dtype=float)          # (W, R, C)
        self.across_range = np.asarray(h5["wall_stress/map_across_range"][()], dtype=float)
        self.up_range = np.asarray(h5["wall_stress/map_up_range"][()], dtype=float)
        self.origin = np.asarray(h5["wall_stress/map_origin"][()], dtype=float)
        self.up_axis = np.asarray(h5["wall_stress/map_up_axis"][()], dtype=float)
        self.rows, self.columns = self.pressure.shape[2], self.pressure.shape[3]
        self.displacement = (np.asarray(h5["series/wall_displacement"][()], dtype=float)
                             if "series/wall_displacement" in h5 else None)

    def rows_between(self, start, end):
        """Series rows with start <= t <= end (the nearest row when none lies between)."""
        tolerance = 1e-9 * max(abs(end), 1e-12)
        rows = np.nonzero((self.time >= start - tolerance) & (self.time <= end + tolerance))[0]
        if len(rows) == 0:
            rows = np.array([int(np.argmin(np.abs(self.time - end)))])
        return rows

    def cell_heights(self, wall, row=None):
        """z of the centre of each map row of `wall`: at the start, or at series row `row` (a moving wall
        displaced; its axes taken as they were, which holds for translations)."""
        lo, hi = self.up_range[wall]
        centres = lo + (np.arange(self.rows) + 0.5) * (hi - lo) / self.rows
        # The across axis is horizontal, so a row's height does not change along it.
        shift = float(self.displacement[row, wall, 2]) if row is not None and self.displacement is not None else 0.0
        return self.origin[wall, 2] + shift + centres * self.up_axis[wall, 2]


def silo_layout(names):
    """The walls a [silo] generates, unfolded: the bin walls side by side (x0, y0, x1, y1: around the
    silo), under each its hopper wall; the rest (floor, outlet, others) in a third row. Returns
    [[wall index or None, ...] per row]."""
    sides = ["x0", "y0", "x1", "y1"]
    bins = [names.index(f"bin_{s}") if f"bin_{s}" in names else None for s in sides]
    hoppers = [names.index(f"hopper_{s}") if f"hopper_{s}" in names else None for s in sides]
    placed = {w for w in bins + hoppers if w is not None}
    others = [w for w in range(len(names)) if w not in placed]
    layout = []
    if any(w is not None for w in bins):
        layout.append(bins)
    if any(w is not None for w in hoppers):
        layout.append(hoppers)
    for start in range(0, len(others), 4):
        layout.append(others[start:start + 4] + [None] * (4 - len(others[start:start + 4])))
    return layout


def hopper_half_angle(h5, time=None):
    """The mean angle (rad) of the walls named hopper_* to the vertical, or None without them."""
    walls = [i for i, name in enumerate(wall_names(h5)) if name.startswith("hopper_")]
    angles = []
    for w in walls:
        v = wall_vertices(h5, w, time)
        n = np.cross(v[1] - v[0], v[2] - v[0])
        angles.append(math.asin(min(1.0, abs(n[2]) / np.linalg.norm(n))))
    return float(np.mean(angles)) if angles else None
