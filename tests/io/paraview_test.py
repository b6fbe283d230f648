#!/usr/bin/python3
"""The XDMF file in a real ParaView (Debian's python3-paraview, pvpython under Xvfb): tests/mpi/
moving.toml (800 beads poured into a bin, pressed by a servo lid, stirred by a paddle, its floor lowered;
contacts in every snapshot) run on one rank, then at every time of the XDMF, against the HDF5 file:
- the particles: as many points as the snapshot has, their positions and radii equal (bit for bit:
  ParaView reads the same doubles), one vertex cell per point;
- the walls: one polygon per wall with the wall's vertices where it is at that time (the moving walls'
  wall_points), its index, active flag and mean pressure;
- the contact lines: one per pair and wall contact of the snapshot, from centre to centre or to the
  contact point, with its normal force, kind and ids;
and, drawn offscreen, the default view (Show, Render; the orientation axes hidden) must colour more than
100 pixels, also with the particles alone, and tools/paraview-view's ready view (spheres by radius coloured by speed, translucent walls,
force tubes) more than 200 pixels of the speed colours and some pixels of the force lines' blue and red.

usage: paraview_test.py SILODEM       (the driver; it starts Xvfb and runs pvpython on this file with --inside OUT.xdmf)
"""
import importlib.machinery
import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))


def grids(data):
    """The leaves of the reader's output by their cells: particles (poly-vertices), walls (triangles,
    quadrilaterals), contacts (poly-lines); ParaView's XDMF reader gives them as unnamed pieces."""
    from vtkmodules.numpy_interface import dataset_adapter as dsa
    from vtkmodules.vtkCommonDataModel import VTK_POLY_LINE, VTK_POLY_VERTEX, VTK_QUAD, VTK_TRIANGLE
    kinds = {VTK_POLY_VERTEX: "particles", VTK_TRIANGLE: "walls", VTK_QUAD: "walls", VTK_POLY_LINE: "contacts"}
    found = {}
    iterator = data.NewIterator()
    iterator.InitTraversal()
    while not iterator.IsDoneWithTraversal():
        leaf = iterator.GetCurrentDataObject()
        if leaf.GetNumberOfCells() > 0:
            kind = kinds.get(leaf.GetCellType(0), f"cell type {leaf.GetCellType(0)}")
            found[kind] = dsa.WrapDataObject(leaf)
        iterator.GoToNextItem()
    return found


def cell_points(grid):
    cells = grid.VTKObject
    return [[cells.GetCell(k).GetPointId(j) for j in range(cells.GetCell(k).GetNumberOfPoints())]
            for k in range(cells.GetNumberOfCells())]


def inside(xdmf):
    import h5py
    import numpy as np
    from paraview import servermanager
    from paraview.simple import GetActiveViewOrCreate, Render, ResetCamera, SaveScreenshot, Show, Xdmf3ReaderS

    reader = Xdmf3ReaderS(FileName=[xdmf])
    times = list(reader.TimestepValues)
    h5 = h5py.File(os.path.splitext(xdmf)[0] + ".h5", "r")
    snapshots = {float(g.attrs["time"]): g for g in h5["snapshots"].values()}
    failures = []
    if sorted(times) != sorted(snapshots):
        failures.append(f"times {times} against the file's snapshots {sorted(snapshots)}")
    walls = h5["walls/vertices"][()]
    corners = [int(np.count_nonzero(~np.isnan(w[:, 0]))) for w in walls]
    lines_seen = wall_lines_seen = 0
    for t in times:
        reader.UpdatePipeline(t)
        found = grids(servermanager.Fetch(reader))
        group = snapshots[t]
        n = group["id"].shape[0]
        data = found.get("particles")
        if n > 0 and data is None:
            failures.append(f"t = {t}: no particle grid")
        elif n > 0:
            points = np.asarray(data.Points)
            if points.shape != (n, 3) or not np.array_equal(points, group["position"][()]):
                failures.append(f"t = {t}: the points differ from {group.name}/position ({points.shape} against {n})")
            if not np.array_equal(np.asarray(data.PointData["radius"]), group["radius"][()]):
                failures.append(f"t = {t}: radius differs from {group.name}/radius")
            cells = data.VTKObject.GetNumberOfCells()
            if cells != n:
                failures.append(f"t = {t}: {cells} cells for {n} points: ParaView's default view would draw nothing")
        # The walls where they are at t: each polygon's corners are the wall's vertices, in order.
        shell = found.get("walls")
        if shell is None:
            failures.append(f"t = {t}: no wall grid")
        else:
            now = group["wall_vertices"][()] if "wall_vertices" in group else walls
            polygons = cell_points(shell)
            points = np.asarray(shell.Points)
            if len(polygons) != len(walls):
                failures.append(f"t = {t}: {len(polygons)} wall polygons for {len(walls)} walls")
            for w, polygon in enumerate(polygons[:len(walls)]):
                if len(polygon) != corners[w] or not np.array_equal(points[polygon], now[w, :corners[w]]):
                    failures.append(f"t = {t}: wall {w}'s polygon is not its vertices")
            if not np.array_equal(np.asarray(shell.CellData["wall"]), np.arange(len(walls))):
                failures.append(f"t = {t}: the walls' index array is wrong")
            if not np.array_equal(np.asarray(shell.CellData["active"]), group["wall_active"][()]):
                failures.append(f"t = {t}: the walls' active flags differ from {group.name}/wall_active")
            if not np.array_equal(np.asarray(shell.CellData["pressure"]), group["wall_mean_pressure"][()],
                                  equal_nan=True):
                failures.append(f"t = {t}: the walls' pressure differs from {group.name}/wall_mean_pressure")
        # The contact lines: pairs' rows, then walls' rows of the snapshot.
        c = group["contacts"]
        pairs, touching = c["pair_id"].shape[0], c["wall"].shape[0]
        lines = found.get("contacts")
        if pairs + touching == 0:
            if lines is not None:
                failures.append(f"t = {t}: contact lines without contacts")
            continue
        if lines is None:
            failures.append(f"t = {t}: no contact lines for {pairs + touching} contacts")
            continue
        ends = np.asarray(lines.Points)[np.array(cell_points(lines))]  # (lines, 2, 3)
        want = np.concatenate((c["pair_position"][()], np.stack((c["wall_centre"][()], c["wall_point"][()]), axis=1)))
        if ends.shape != want.shape or not np.array_equal(ends, want):
            failures.append(f"t = {t}: {len(ends)} lines for {pairs} pair and {touching} wall contacts, "
                            "or their ends are not the centres and contact points")
        force = np.concatenate((c["pair_normal_force"][()], c["wall_normal_force"][()]))
        if not np.array_equal(np.asarray(lines.CellData["normal_force"]), force):
            failures.append(f"t = {t}: the lines' normal_force differs from the contacts'")
        kind = np.asarray(lines.CellData["kind"])
        ids = np.asarray(lines.CellData["particle_id"])
        if not (np.array_equal(kind, np.repeat([0, 1], [pairs, touching]))
                and np.array_equal(ids[:pairs], c["pair_id"][()].astype(np.int64))
                and np.array_equal(ids[pairs:, 0], c["wall_particle_id"][()].astype(np.int64))
                and np.array_equal(np.asarray(lines.CellData["wall"])[pairs:], c["wall"][()])):
            failures.append(f"t = {t}: the lines' kind, particle_id or wall differ from the contacts'")
        lines_seen += pairs + touching
        wall_lines_seen += touching
    print(f"contact lines checked: {lines_seen}, {wall_lines_seen} of them against walls")
    if wall_lines_seen == 0 or lines_seen == wall_lines_seen:
        failures.append("the run has no pair or no wall contacts: the lines were not all tested")
    # The default view, offscreen: everything, then the particles alone (their vertex cells must draw).
    from PIL import Image
    from paraview.simple import ExtractCellsByType, Hide
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [400, 300]
    view.OrientationAxesVisibility = 0  # only the data draws
    reader.UpdatePipeline(times[-1])
    particles = ExtractCellsByType(Input=reader, CellTypes=["Polyvertex"])
    for label, source in (("default view", reader), ("default view of the particles alone", particles)):
        Show(source, view)
        ResetCamera(view)
        Render(view)
        png = os.path.join(os.path.dirname(xdmf), "default.png")
        SaveScreenshot(png, view, ImageResolution=[400, 300])
        Hide(source, view)
        image = np.asarray(Image.open(png).convert("RGB")).astype(int)
        background = image[0, 0]
        coloured = int(np.count_nonzero(np.any(np.abs(image - background) > 30, axis=-1)))
        print(f"{label}: {coloured} pixels drawn of {image.shape[0] * image.shape[1]}")
        if coloured <= 100:
            failures.append(f"the {label} draws {coloured} pixels: empty")
    # tools/paraview-view's ready view: spheres coloured by speed (viridis: pixels far from grey).
    loader = importlib.machinery.SourceFileLoader("paraview_view", os.path.join(here, "..", "..", "tools", "paraview-view"))
    tool = importlib.util.module_from_spec(importlib.util.spec_from_loader("paraview_view", loader))
    loader.exec_module(tool)
    ready = tool.view(xdmf, "velocity", (300, 400))
    png = os.path.join(os.path.dirname(xdmf), "ready.png")
    tool.save(ready, times[-1], png)
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    hues = int(np.count_nonzero(image.max(axis=-1) - image.min(axis=-1) > 60))
    # The force lines' blue and red (viridis, the spheres' map, has neither so saturated).
    blue = int(np.count_nonzero((b - r > 100) & (b - g > 60)))
    red = int(np.count_nonzero((r - g > 80) & (r - b > 80)))
    print(f"ready view: {hues} coloured pixels of {image.shape[0] * image.shape[1]}; force lines: {blue} blue, {red} red")
    if hues <= 200:
        failures.append(f"tools/paraview-view's view has {hues} coloured pixels: no spheres drawn")
    if blue == 0 or red == 0:
        failures.append(f"tools/paraview-view's view shows {blue} blue and {red} red pixels: force lines missing")
    for failure in failures:
        print("FAIL:", failure)
    print(f"checked {len(times)} times")
    return 1 if failures else 0


def main(silodem):
    pvpython = shutil.which("pvpython")
    xvfb = shutil.which("Xvfb")
    if not pvpython or not xvfb:
        print("FAIL: pvpython or Xvfb is missing: tools/install-deps installs python3-paraview and xvfb")
        return 1
    with tempfile.TemporaryDirectory() as work:
        subprocess.run([os.path.abspath(silodem), "run", os.path.join(here, "..", "mpi", "moving.toml"), "--quiet"],
                       cwd=work, check=True)
        # ParaView on our own X server; again on a new server only if it could not be reached ("bad X
        # server connection": seen in loaded full suites, once on two servers in a row), never after a
        # failed check.
        attempts = 3
        for attempt in range(1, attempts + 1):
            code, output = render_inside(pvpython, xvfb, work)
            sys.stdout.write(output)
            if code == 0 or "bad X server connection" not in output or attempt == attempts:
                return code
            print("paraview_test: the X server could not be reached; once more on a new one")
            time.sleep(1.0)


def render_inside(pvpython, xvfb, work):
    """(exit code, output) of pvpython on this file with --inside, under a new Xvfb."""
    # Our own X server on a free display, which it names once it accepts connections (xvfb-run -a
    # raced for :99 under a loaded suite). A 24-bit screen and Mesa's software renderer: ParaView
    # needs OpenGL 3.2, which Xvfb's default 8-bit screen does not give.
    server = subprocess.Popen([xvfb, "-displayfd", "1", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    try:
        display = server.stdout.readline().decode().strip()
        if not display.isdigit():
            return 1, f"FAIL: Xvfb did not start (it said {display!r})\n"
        environment = dict(os.environ, DISPLAY=":" + display, LIBGL_ALWAYS_SOFTWARE="1")
        done = subprocess.run([pvpython, os.path.abspath(__file__), "--inside", os.path.join(work, "out.xdmf")],
                              cwd=work, env=environment, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        return done.returncode, done.stdout
    finally:
        server.terminate()
        server.wait()

if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--inside":
        code = inside(sys.argv[2])
        sys.stdout.flush()
        os._exit(code)  # ParaView's X teardown under Xvfb fails (GLXBadContext) after the work is done
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip().splitlines()[-1])
    sys.exit(main(sys.argv[1]))
