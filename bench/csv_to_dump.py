#!/usr/bin/env python3
"""Write the last step of a repro particles.csv as a LIGGGHTS-style `dump custom` file
(`id type x y z vx vy vz radius`), so that bench/liggghts/aor_from_dump.py reads both
codes' heaps the same way.

particles.csv (header step,time,id,x,y,z,vx,vy,vz,wx,wy,wz) has no radius: it is taken
from the scene's particles CSV (column `radius`, rows in particle-id order), or --radius.

Usage: csv_to_dump.py PARTICLES_CSV OUT_DUMP [--radii particles_init.csv | --radius 5e-4]
Plain python3 (no numpy needed).
"""
import argparse
import csv
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("particles")
    ap.add_argument("out")
    ap.add_argument("--radii", default=None, help="CSV with a radius column, one row per particle id")
    ap.add_argument("--radius", type=float, default=None)
    a = ap.parse_args()

    last_step, rows = None, []
    with open(a.particles) as f:
        for r in csv.DictReader(f):
            s = int(r["step"])
            if s != last_step:
                last_step, rows = s, []
            rows.append(r)
    if not rows:
        sys.exit("no rows in %s" % a.particles)
    if a.radii:
        with open(a.radii) as f:
            radii = [float(r["radius"]) for r in csv.DictReader(f)]
    elif a.radius:
        radii = None
    else:
        sys.exit("need --radii or --radius")
    rows.sort(key=lambda r: int(r["id"]))
    xs = [float(r["x"]) for r in rows]
    ys = [float(r["y"]) for r in rows]
    zs = [float(r["z"]) for r in rows]
    with open(a.out, "w") as f:
        f.write("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n%d\n" % (last_step, len(rows)))
        f.write("ITEM: BOX BOUNDS ff ff ff\n%.10e %.10e\n%.10e %.10e\n%.10e %.10e\n"
                % (min(xs), max(xs), min(ys), max(ys), min(zs), max(zs)))
        f.write("ITEM: ATOMS id type x y z vx vy vz radius\n")
        for r in rows:
            i = int(r["id"])
            rad = radii[i] if radii is not None else a.radius
            f.write("%d 1 %s %s %s %s %s %s %.10e\n" % (i + 1, r["x"], r["y"], r["z"], r["vx"], r["vy"], r["vz"], rad))
    print("dump: %s (step %d, %d particles)" % (a.out, last_step, len(rows)))


if __name__ == "__main__":
    main()
