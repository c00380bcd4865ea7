#!/usr/bin/env python3
"""Writes scenarios/files/urban-drive-trajectory.csv: a car driving a loop of street centre
lines through the generated "hongkong" city of five-receivers.yaml (and urban-drive.yaml) at a
constant speed, one point per second, with the header t_s,lat_deg,lon_deg,height_m.

The city comes from `canyon model generate` (same preset, seed, size and origin as the
scenario's city stanza); the streets are the bands crossing the whole area that no building
footprint enters. The loop runs along two east-west and two north-south streets chosen so that
its length is speed * duration (or the streets given with --ew and --ns); every point of the
path (not only the samples) is checked to keep at least --margin-m from every building
footprint. Without options it writes CAR's trajectory; the other cars of urban-drive.yaml:

  CAR2  --ew 3 4 --ns 0 8 --reverse --start-m 597 --out .../urban-drive-trajectory-car2.csv
  CAR3  --ew 0 7 --ns 4 5 --out .../urban-drive-trajectory-car3.csv
  CAR4  --ew 1 2 --ns 1 8 --reverse --start-m 300 --out .../urban-drive-trajectory-car4.csv

--list prints the streets (their indices, south to north and west to east) and exits.

Usage: scenarios/scripts/urban_drive_trajectory.py --canyon build/tools/canyon \
           [--out scenarios/files/urban-drive-trajectory.csv] [--ew I J --ns K L]
           [--reverse] [--start-m S] [--list]
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

# The city stanza of five-receivers.yaml / urban-drive.yaml.
PRESET, SEED, SIZE_M = "hongkong", 1735, 600.0
ORIGIN = (22.298344, 114.179160, 0.0)

A, F = 6378137.0, 1.0 / 298.257223563
E2 = F * (2.0 - F)


def ecef_from_geodetic(lat, lon, h):
    n = A / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
    return ((n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon),
            (n * (1.0 - E2) + h) * math.sin(lat))


def geodetic_from_ecef(x, y, z):
    lon = math.atan2(y, x)
    p = math.hypot(x, y)
    lat = math.atan2(z, p * (1.0 - E2))
    for _ in range(10):
        n = A / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
        h = p / math.cos(lat) - n
        lat = math.atan2(z, p * (1.0 - E2 * n / (n + h)))
    n = A / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
    return lat, lon, p / math.cos(lat) - n


def geodetic_from_enu(e, n, u):
    lat0, lon0 = math.radians(ORIGIN[0]), math.radians(ORIGIN[1])
    x0, y0, z0 = ecef_from_geodetic(lat0, lon0, ORIGIN[2])
    sl, cl, so, co = math.sin(lat0), math.cos(lat0), math.sin(lon0), math.cos(lon0)
    x = x0 - so * e - sl * co * n + cl * co * u
    y = y0 + co * e - sl * so * n + cl * so * u
    z = z0 + cl * n + sl * u
    lat, lon, h = geodetic_from_ecef(x, y, z)
    return math.degrees(lat), math.degrees(lon), h


def footprints(obj_path):
    """(min_e, min_n, max_e, max_n) of every object of the OBJ."""
    boxes, current = [], None
    for line in open(obj_path):
        if line.startswith("o "):
            if current:
                boxes.append(current)
            current = [math.inf, math.inf, -math.inf, -math.inf]
        elif line.startswith("v ") and current is not None:
            x, y = map(float, line.split()[1:3])
            current = [min(current[0], x), min(current[1], y), max(current[2], x),
                       max(current[3], y)]
    if current:
        boxes.append(current)
    return boxes


def free_bands(boxes, axis):
    """Intervals of the coordinate `axis` (0 east, 1 north) that no footprint covers."""
    half = SIZE_M / 2.0
    spans = sorted((b[axis], b[axis + 2]) for b in boxes)
    bands, edge = [], -half
    for lo, hi in spans:
        if lo > edge:
            bands.append((edge, lo))
        edge = max(edge, hi)
    if edge < half:
        bands.append((edge, half))
    # Streets only: wider than 8 m, away from the area's border.
    return [(lo, hi) for lo, hi in bands if hi - lo > 8.0 and lo > -half + 1 and hi < half - 1]


def distance_to_box(e, n, b):
    de = max(b[0] - e, 0.0, e - b[2])
    dn = max(b[1] - n, 0.0, n - b[3])
    return math.hypot(de, dn)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--canyon", required=True, help="the canyon executable")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "..", "files",
                                                  "urban-drive-trajectory.csv"))
    ap.add_argument("--speed-mps", type=float, default=10.0)
    ap.add_argument("--duration-s", type=float, default=120.0)
    ap.add_argument("--height-m", type=float, default=1.8, help="antenna height above the ground")
    ap.add_argument("--margin-m", type=float, default=3.0)
    ap.add_argument("--ew", type=int, nargs=2, metavar=("I", "J"),
                    help="the east-west streets of the loop (indices, south to north)")
    ap.add_argument("--ns", type=int, nargs=2, metavar=("K", "L"),
                    help="the north-south streets of the loop (indices, west to east)")
    ap.add_argument("--reverse", action="store_true",
                    help="drive the loop clockwise (default: east along its southern street "
                         "first, anticlockwise)")
    ap.add_argument("--start-m", type=float, default=0.0,
                    help="start this far along the loop, in the driving direction, from its "
                         "south-west corner")
    ap.add_argument("--list", action="store_true", help="print the streets and exit")
    args = ap.parse_args()
    if (args.ew is None) != (args.ns is None):
        sys.exit("--ew and --ns go together")

    with tempfile.TemporaryDirectory() as tmp:
        obj = os.path.join(tmp, "city.obj")
        subprocess.run([args.canyon, "model", "generate", "--preset", PRESET, "--seed", str(SEED),
                        "--size-m", str(SIZE_M), "--origin", *map(str, ORIGIN), "--out", obj],
                       check=True, stdout=subprocess.DEVNULL)
        boxes = footprints(obj)
    ew = free_bands(boxes, 1)  # east-west streets: bands of north
    ns = free_bands(boxes, 0)  # north-south streets: bands of east
    centre = lambda band: 0.5 * (band[0] + band[1])
    if args.list:
        for name, bands, axis in (("east-west", ew, "north"), ("north-south", ns, "east")):
            for k, b in enumerate(bands):
                print(f"{name} {k}: {axis} {b[0]:.2f} .. {b[1]:.2f} m (centre {centre(b):.2f})")
        return
    length = args.speed_mps * args.duration_s
    if args.ew is not None:
        (i, j), (k, l) = sorted(args.ew), sorted(args.ns)
        if not (0 <= i < j < len(ew) and 0 <= k < l < len(ns)):
            sys.exit(f"--ew needs two of 0..{len(ew) - 1}, --ns two of 0..{len(ns) - 1}")
        n0, n1, e0, e1 = centre(ew[i]), centre(ew[j]), centre(ns[k]), centre(ns[l])
        perimeter = 2.0 * ((n1 - n0) + (e1 - e0))
    else:
        # The loop whose perimeter is closest to the drive's length, around the origin if
        # possible.
        best = None
        for i, s1 in enumerate(ew):
            for s2 in ew[i + 1:]:
                for j, w1 in enumerate(ns):
                    for w2 in ns[j + 1:]:
                        n0, n1, e0, e1 = centre(s1), centre(s2), centre(w1), centre(w2)
                        perimeter = 2.0 * ((n1 - n0) + (e1 - e0))
                        score = abs(perimeter - length) + 0.1 * (abs(n0 + n1) + abs(e0 + e1))
                        if perimeter <= length + 1e-9 and (best is None or score < best[0]):
                            best = (score, n0, n1, e0, e1, perimeter)
        if best is None:
            sys.exit("no loop of streets short enough")
        _, n0, n1, e0, e1, perimeter = best
    corners = [(e0, n0), (e1, n0), (e1, n1), (e0, n1), (e0, n0)]
    if args.reverse:
        corners.reverse()

    def point_at(s):  # along the loop, wrapping around (a loop shorter than the drive repeats)
        s = (s + args.start_m) % perimeter
        for (ea, na), (eb, nb) in zip(corners, corners[1:]):
            seg = math.hypot(eb - ea, nb - na)
            if s <= seg:
                return ea + (eb - ea) * s / seg, na + (nb - na) * s / seg
            s -= seg
        return corners[-1]

    # Every 0.5 m of the path keeps the margin from every footprint.
    worst = math.inf
    for k in range(int(perimeter / 0.5) + 1):
        e, n = point_at(0.5 * k)
        worst = min(worst, min(distance_to_box(e, n, b) for b in boxes))
    if worst < args.margin_m:
        sys.exit(f"the loop comes within {worst:.2f} m of a building")

    with open(args.out, "w") as out:
        out.write(f"# Generated by scenarios/scripts/urban_drive_trajectory.py: a loop of street "
                  f"centre lines (north {n0:.2f} and {n1:.2f} m, east {e0:.2f} and {e1:.2f} m in\n"
                  f"# the ENU frame of the city origin {ORIGIN[0]}, {ORIGIN[1]}), {perimeter:.1f} m "
                  f"at {args.speed_mps} m/s, at least {worst:.1f} m from every building.\n")
        if args.reverse or args.start_m:
            out.write(f"# Driven {'clockwise' if args.reverse else 'anticlockwise'}, from "
                      f"{args.start_m:g} m along the loop from its south-west corner.\n")
        out.write("t_s,lat_deg,lon_deg,height_m\n")
        for k in range(int(round(args.duration_s)) + 1):
            e, n = point_at(args.speed_mps * k)
            lat, lon, h = geodetic_from_enu(e, n, args.height_m)
            out.write(f"{k},{lat:.9f},{lon:.9f},{h:.3f}\n")
    print(f"wrote {args.out}: loop {perimeter:.1f} m (north {n0:.2f}/{n1:.2f}, east {e0:.2f}/{e1:.2f}),"
          f" closest building {worst:.2f} m")


if __name__ == "__main__":
    main()
