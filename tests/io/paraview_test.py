#!/usr/bin/python3
"""The XDMF file in a real ParaView (Debian's python3-paraview, pvpython under Xvfb): tests/mpi/
moving.toml (800 beads poured into a bin, pressed, stirred, its floor lowered) run on one rank, then at
every time of the XDMF: as many points as the snapshot has particles, their positions and radii equal to
the HDF5 file's (bit for bit: ParaView reads the same doubles), one vertex cell per point; and the
default view (Show, Render; the orientation axes hidden) drawn offscreen must colour more than 100
pixels (with points but no cells it colours none), and tools/paraview-view's ready view (spheres by
radius, coloured by speed) more than 200 pixels far from grey.

usage: paraview_test.py SILODEM       (the driver; it starts Xvfb and runs pvpython on this file with --inside OUT.xdmf)
"""
import importlib.machinery
import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))


def inside(xdmf):
    import h5py
    import numpy as np
    from paraview import servermanager
    from paraview.simple import GetActiveViewOrCreate, Render, ResetCamera, SaveScreenshot, Show, Xdmf3ReaderS
    from vtkmodules.numpy_interface import dataset_adapter as dsa

    reader = Xdmf3ReaderS(FileName=[xdmf])
    times = list(reader.TimestepValues)
    h5 = h5py.File(os.path.splitext(xdmf)[0] + ".h5", "r")
    snapshots = {float(g.attrs["time"]): g for g in h5["snapshots"].values() if g["id"].shape[0] > 0}
    failures = []
    if sorted(times) != sorted(snapshots):
        failures.append(f"times {times} against the file's non-empty snapshots {sorted(snapshots)}")
    for t in times:
        reader.UpdatePipeline(t)
        data = dsa.WrapDataObject(servermanager.Fetch(reader))
        group = snapshots[t]
        n = group["id"].shape[0]
        points = np.asarray(data.Points)
        if points.shape != (n, 3) or not np.array_equal(points, group["position"][()]):
            failures.append(f"t = {t}: the points differ from {group.name}/position ({points.shape} against {n})")
        if not np.array_equal(np.asarray(data.PointData["radius"]), group["radius"][()]):
            failures.append(f"t = {t}: radius differs from {group.name}/radius")
        cells = data.VTKObject.GetNumberOfCells()
        if cells != n:
            failures.append(f"t = {t}: {cells} cells for {n} points: ParaView's default view would draw nothing")
    # The default view, offscreen.
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [400, 300]
    view.OrientationAxesVisibility = 0  # only the data draws
    reader.UpdatePipeline(times[-1])
    Show(reader, view)
    ResetCamera(view)
    Render(view)
    png = os.path.join(os.path.dirname(xdmf), "default.png")
    SaveScreenshot(png, view, ImageResolution=[400, 300])
    from PIL import Image
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    background = image[0, 0]
    coloured = int(np.count_nonzero(np.any(np.abs(image - background) > 30, axis=-1)))
    print(f"default view: {coloured} pixels drawn of {image.shape[0] * image.shape[1]}")
    if coloured <= 100:
        failures.append(f"the default view draws {coloured} pixels: empty")
    # tools/paraview-view's ready view: spheres coloured by speed (viridis: pixels far from grey).
    loader = importlib.machinery.SourceFileLoader("paraview_view", os.path.join(here, "..", "..", "tools", "paraview-view"))
    tool = importlib.util.module_from_spec(importlib.util.spec_from_loader("paraview_view", loader))
    loader.exec_module(tool)
    ready = tool.view(xdmf, "velocity", (300, 400))
    png = os.path.join(os.path.dirname(xdmf), "ready.png")
    tool.save(*ready, times[-1], png)
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    hues = int(np.count_nonzero(image.max(axis=-1) - image.min(axis=-1) > 60))
    print(f"ready view: {hues} coloured pixels of {image.shape[0] * image.shape[1]}")
    if hues <= 200:
        failures.append(f"tools/paraview-view's view has {hues} coloured pixels: no spheres drawn")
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
        # Our own X server on a free display, which it names once it accepts connections (xvfb-run -a
        # raced for :99 under a loaded suite). A 24-bit screen and Mesa's software renderer: ParaView
        # needs OpenGL 3.2, which Xvfb's default 8-bit screen does not give.
        server = subprocess.Popen([xvfb, "-displayfd", "1", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                                  stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        try:
            display = server.stdout.readline().decode().strip()
            if not display.isdigit():
                print(f"FAIL: Xvfb did not start (it said {display!r})")
                return 1
            environment = dict(os.environ, DISPLAY=":" + display, LIBGL_ALWAYS_SOFTWARE="1")
            done = subprocess.run([pvpython, os.path.abspath(__file__), "--inside", os.path.join(work, "out.xdmf")],
                                  cwd=work, env=environment)
            return done.returncode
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
