#!/usr/bin/python3
"""Writes the silo benchmark's walls as ASCII STL for LIGGGHTS (bench/liggghts/silo.in): the same
surfaces as jobs/bench/silo.toml's [silo] (bin 0.189 x 0.126 x 0.4 m over a flat floor with a centred
4 cm x 4 cm outlet): bin.stl (4 walls), floor.stl (the floor around the outlet), outlet.stl.

Usage (in the folder LIGGGHTS runs in): /usr/bin/python3 silo-walls.py
"""
WIDTH, DEPTH, HEIGHT, OUTLET = 0.189, 0.126, 0.4, 0.04
X, Y, O = WIDTH / 2, DEPTH / 2, OUTLET / 2


def quad(a, b, c, d):
    """Two triangles; their vertex order gives the normal by the right-hand rule (into the silo)."""
    return [(a, b, c), (a, c, d)]


def write(name, triangles):
    with open(name + ".stl", "w") as f:
        f.write(f"solid {name}\n")
        for tri in triangles:
            u = [tri[1][k] - tri[0][k] for k in range(3)]
            v = [tri[2][k] - tri[0][k] for k in range(3)]
            n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
            f.write("  facet normal %g %g %g\n    outer loop\n" % n)
            for p in tri:
                f.write("      vertex %.6f %.6f %.6f\n" % p)
            f.write("    endloop\n  endfacet\n")
        f.write(f"endsolid {name}\n")


H = HEIGHT
write("bin", quad((-X, -Y, 0), (-X, Y, 0), (-X, Y, H), (-X, -Y, H))      # x0, normal +x
      + quad((X, -Y, 0), (X, -Y, H), (X, Y, H), (X, Y, 0))               # x1, normal -x
      + quad((-X, -Y, 0), (-X, -Y, H), (X, -Y, H), (X, -Y, 0))           # y0, normal +y
      + quad((-X, Y, 0), (X, Y, 0), (X, Y, H), (-X, Y, H)))              # y1, normal -y
write("floor", quad((-X, -Y, 0), (-O, -Y, 0), (-O, Y, 0), (-X, Y, 0))    # x < -O, normal +z
      + quad((O, -Y, 0), (X, -Y, 0), (X, Y, 0), (O, Y, 0))               # x > O
      + quad((-O, -Y, 0), (O, -Y, 0), (O, -O, 0), (-O, -O, 0))           # y < -O
      + quad((-O, O, 0), (O, O, 0), (O, Y, 0), (-O, Y, 0)))              # y > O
write("outlet", quad((-O, -O, 0), (O, -O, 0), (O, O, 0), (-O, O, 0)))
