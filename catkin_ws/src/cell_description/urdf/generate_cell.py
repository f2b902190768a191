#!/usr/bin/env python3
"""Generates the cell description: urdf/cell.urdf and every mesh under urdf/meshes/.

The project owns this generator and commits its output. Run it after changing the geometry here
or a sensor pose in config/sensors.yaml:

    ./cell generate            (or: /usr/bin/python3 urdf/generate_cell.py)

Output is deterministic (same input, same bytes), so a test can check that the committed files
are current: `generate_cell.py --check` regenerates into a temporary folder and compares.

Geometry is built from lofts between superellipse profiles (boxes, rounded boxes, cylinders,
tapers), which is enough to give each link of the ABB IRB 4600-60/2.05 its real silhouette.
Every robot link gets two meshes: `visual/` (fine tessellation, for rviz) and `collision/`
(coarse, for the depth renderer and the Bullet world; the whole robot stays far below 20k
triangles). Units are metres; each mesh is expressed in its link frame. Kinematics and limits
follow shared/cell_facts.md (the public ROS-Industrial description's numbers).
"""
import argparse
import filecmp
import math
import os
import shutil
import struct
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
PACKAGE_URI = "package://cell_description/urdf/meshes"


# --------------------------------------------------------------------------------------------
# Small geometry kernel: meshes as vertex and triangle lists, rigid transforms, lofts.
# --------------------------------------------------------------------------------------------
def rot_rpy(r, p, y):
    """Rotation matrix of URDF fixed-axis roll-pitch-yaw: R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]


class Mesh:
    def __init__(self):
        self.v = []  # [(x, y, z)]
        self.f = []  # [(i, j, k)], counter-clockwise seen from outside

    def add(self, other):
        base = len(self.v)
        self.v.extend(other.v)
        self.f.extend((a + base, b + base, c + base) for a, b, c in other.f)
        return self

    def transformed(self, xyz=(0, 0, 0), rpy=(0, 0, 0)):
        R = rot_rpy(*rpy)
        out = Mesh()
        out.f = list(self.f)
        for x, y, z in self.v:
            out.v.append(tuple(R[i][0] * x + R[i][1] * y + R[i][2] * z + xyz[i] for i in range(3)))
        return out


def superellipse(a, b, exponent, n, cx=0.0, cy=0.0):
    """n points of |x/a|^e + |y/b|^e = 1 counter-clockwise; e=2 is an ellipse, large e a box."""
    pts = []
    for i in range(n):
        t = 2.0 * math.pi * (i + 0.5) / n
        c, s = math.cos(t), math.sin(t)
        x = a * math.copysign(abs(c) ** (2.0 / exponent), c)
        y = b * math.copysign(abs(s) ** (2.0 / exponent), s)
        pts.append((cx + x, cy + y))
    return pts


def loft(profile0, z0, profile1, z1):
    """Closed solid between two convex profiles (same point count) in planes z=z0 and z=z1."""
    assert len(profile0) == len(profile1)
    n = len(profile0)
    m = Mesh()
    for x, y in profile0:
        m.v.append((x, y, z0))
    for x, y in profile1:
        m.v.append((x, y, z1))
    for i in range(n):
        j = (i + 1) % n
        m.f.append((i, j, n + j))
        m.f.append((i, n + j, n + i))
    for i in range(1, n - 1):  # caps as fans: bottom faces -z, top faces +z
        m.f.append((0, i + 1, i))
        m.f.append((n, n + i, n + i + 1))
    if z1 < z0:  # keep outward orientation
        m.f = [(a, c, b) for a, b, c in m.f]
    return m


# Orientation that takes the local z axis (the loft axis) onto a cell axis.
AXIS_RPY = {"z": (0.0, 0.0, 0.0), "x": (0.0, math.pi / 2, 0.0), "y": (-math.pi / 2, 0.0, 0.0)}


def prism(axis, start, end, profile0, profile1=None, at=(0.0, 0.0, 0.0)):
    """Loft along `axis` ('x', 'y' or 'z') from coordinate `start` to `end`, placed at `at`.
    Profiles are in the plane normal to the axis, in the local frame of AXIS_RPY[axis]."""
    m = loft(profile0, start, profile1 or profile0, end)
    return m.transformed(at, AXIS_RPY[axis])


class Detail:
    """Tessellation level: `round` points on a circle, `box` points on a rounded box outline."""

    def __init__(self, round_n, box_n):
        self.round_n, self.box_n = round_n, box_n

    def circle(self, r, cx=0.0, cy=0.0):
        return superellipse(r, r, 2.0, self.round_n, cx, cy)

    def rbox(self, a, b, cx=0.0, cy=0.0, squareness=6.0):
        return superellipse(a, b, squareness, self.box_n, cx, cy)

    def cylinder(self, axis, r, start, end, at=(0.0, 0.0, 0.0), r_end=None):
        return prism(axis, start, end, self.circle(r), self.circle(r_end if r_end else r), at)


def box(size, center=(0.0, 0.0, 0.0)):
    sx, sy, sz = (s / 2.0 for s in size)
    rect = [(-sx, -sy), (sx, -sy), (sx, sy), (-sx, sy)]
    return loft(rect, -sz, rect, sz).transformed(center)


VISUAL = Detail(round_n=72, box_n=56)
COLLISION = Detail(round_n=24, box_n=24)


def write_stl(path, mesh, name):
    """Binary STL, float32, facet normals from the winding. Deterministic bytes."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    header = ("cell_description generator: %s" % name).encode()[:80].ljust(80, b" ")
    with open(path, "wb") as fh:
        fh.write(header)
        fh.write(struct.pack("<I", len(mesh.f)))
        for a, b, c in mesh.f:
            pa, pb, pc = mesh.v[a], mesh.v[b], mesh.v[c]
            u = [pb[i] - pa[i] for i in range(3)]
            w = [pc[i] - pa[i] for i in range(3)]
            nrm = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
            length = math.sqrt(sum(x * x for x in nrm)) or 1.0
            fh.write(struct.pack("<3f", *[x / length for x in nrm]))
            for p in (pa, pb, pc):
                fh.write(struct.pack("<3f", *p))
            fh.write(b"\0\0")


# --------------------------------------------------------------------------------------------
# The robot: ABB IRB 4600-60/2.05. Each function returns the link's solid in its link frame.
# --------------------------------------------------------------------------------------------
def base_link(d):
    m = Mesh()
    m.add(prism("z", 0.0, 0.06, d.rbox(0.45, 0.35, squareness=8.0)))  # foot plate 0.9 x 0.7 m
    m.add(prism("z", 0.06, 0.25, d.rbox(0.34, 0.30, squareness=4.0),
                d.rbox(0.30, 0.30, squareness=2.0)))
    return m


def link_1(d):  # turret; frame at joint_1 (z 0.495 above the foot)
    m = Mesh()
    m.add(d.cylinder("z", 0.31, -0.245, -0.17))  # rotating disc
    m.add(prism("z", -0.17, 0.05, d.rbox(0.28, 0.27, cx=0.05, squareness=3.0),
                d.rbox(0.24, 0.26, cx=0.13, squareness=5.0)))
    m.add(d.cylinder("y", 0.21, -0.27, 0.27, at=(0.175, 0.0, 0.0)))  # shoulder hub
    m.add(d.cylinder("y", 0.11, 0.27, 0.46, at=(0.175, 0.0, 0.0)))  # axis-2 motor
    m.add(d.cylinder("z", 0.085, -0.17, 0.12, at=(-0.16, 0.17, 0.0)))  # axis-1 motor
    return m


def link_2(d):  # upper arm; frame at joint_2, arm along +z to joint_3 at z 0.900
    m = Mesh()
    m.add(d.cylinder("y", 0.19, -0.16, 0.16))
    m.add(prism("z", 0.0, 0.9, d.rbox(0.15, 0.13, squareness=5.0), d.rbox(0.11, 0.12, squareness=5.0)))
    m.add(d.cylinder("y", 0.16, -0.15, 0.15, at=(0.0, 0.0, 0.9)))
    return m


def link_3(d):  # elbow housing with the wrist motors; frame at joint_3
    m = Mesh()
    # Profile in the (y, z) plane of the x-axis loft: local x -> cell z... use AXIS_RPY["x"]:
    # local (u, v) of the profile map to (-z, y) of the link frame.
    m.add(prism("x", -0.38, 0.30, d.rbox(0.17, 0.16, cx=-0.10, squareness=5.0),
                d.rbox(0.14, 0.14, cx=-0.175, squareness=5.0)))
    for y, z in ((-0.075, 0.23), (0.075, 0.23), (0.0, 0.06)):
        m.add(d.cylinder("x", 0.06, -0.56, -0.38, at=(0.0, y, z)))
    return m


def link_4(d):  # forearm tube; frame on the axis-4 line, joint_5 at x 0.960
    m = Mesh()
    m.add(d.cylinder("x", 0.11, 0.28, 0.80, r_end=0.09))
    for y in (-0.10, 0.10):
        m.add(box((0.20, 0.04, 0.15), center=(0.89, y, 0.0)))
        m.add(d.cylinder("y", 0.075, y - 0.02, y + 0.02, at=(0.96, 0.0, 0.0)))
    return m


def link_5(d):  # wrist; frame at joint_5, joint_6 at x 0.135
    m = Mesh()
    m.add(d.cylinder("y", 0.075, -0.08, 0.08))
    m.add(d.cylinder("x", 0.065, 0.0, 0.115))
    return m


def link_6(d):  # flange (ISO 9409 style disc); frame at joint_6 = flange face
    return d.cylinder("x", 0.0625, -0.02, 0.0)


ROBOT_LINKS = [base_link, link_1, link_2, link_3, link_4, link_5, link_6]

# joint: (name, parent, child, xyz, axis, lower_deg, upper_deg, max_speed_rad_s), cell_facts.md
ROBOT_JOINTS = [
    ("joint_1", "base_link", "link_1", (0, 0, 0.495), (0, 0, 1), -180, 180, 3.054),
    ("joint_2", "link_1", "link_2", (0.175, 0, 0), (0, 1, 0), -90, 150, 3.054),
    ("joint_3", "link_2", "link_3", (0, 0, 0.900), (0, 1, 0), -180, 75, 3.054),
    ("joint_4", "link_3", "link_4", (0, 0, 0.175), (1, 0, 0), -400, 400, 4.363),
    ("joint_5", "link_4", "link_5", (0.960, 0, 0), (0, 1, 0), -125, 120, 4.363),
    ("joint_6", "link_5", "link_6", (0.135, 0, 0), (1, 0, 0), -400, 400, 6.283),
]

# Track (7th axis, ours): along x, 3.0 m travel, carriage top 0.25 m above the floor.
TRACK_Y = -0.9
TRACK_TRAVEL = 3.0
TRACK_SPEED = 1.0  # m/s (ours)
CARRIAGE_TOP = 0.25
RAIL_TOP = 0.08


def track_base(d):
    m = Mesh()
    half = TRACK_TRAVEL / 2 + 0.55
    m.add(box((2 * half, 0.60, 0.02), center=(0, 0, 0.01)))
    for y in (-0.22, 0.22):  # two rails
        m.add(box((2 * half, 0.08, RAIL_TOP - 0.02), center=(0, y, 0.02 + (RAIL_TOP - 0.02) / 2)))
    return m


def track_carriage(d):  # the "sliding plate"
    return prism("z", RAIL_TOP, CARRIAGE_TOP, d.rbox(0.50, 0.45, squareness=10.0))


# --------------------------------------------------------------------------------------------
# End-effector stack and tools (each along +z of its frame; the tool frame is its mount face).
# --------------------------------------------------------------------------------------------
FT_LENGTH = 0.060
CHANGER_LENGTH = 0.055


def ft_sensor(d):
    return d.cylinder("z", 0.052, 0.0, FT_LENGTH)


def quick_changer(d):
    m = d.cylinder("z", 0.063, 0.0, CHANGER_LENGTH)
    m.add(box((0.05, 0.03, 0.035), center=(0.07, 0.0, 0.03)))  # pneumatic/signal module
    return m


TOOLS = {
    # name: TCP offset along z of the tool frame (m)
    "spindle": 0.355,
    "fluidjet_lance": 0.430,
    "qa_head": 0.235,
}


def spindle(d):  # abrasive-finishing electro-spindle with a disc
    m = d.cylinder("z", 0.063, 0.0, 0.02)
    m.add(d.cylinder("z", 0.055, 0.02, 0.28))
    m.add(d.cylinder("z", 0.025, 0.28, 0.345, r_end=0.018))
    m.add(d.cylinder("z", 0.045, 0.345, 0.355))
    return m


def fluidjet_lance(d):  # high-pressure fluid-jet polishing lance
    m = d.cylinder("z", 0.063, 0.0, 0.02)
    m.add(d.cylinder("z", 0.045, 0.02, 0.09))
    m.add(d.cylinder("z", 0.012, 0.09, 0.42, r_end=0.008))
    m.add(d.cylinder("z", 0.006, 0.42, 0.43))
    return m


def qa_head(d):  # quality assessment head (chromatic white-light sensor)
    m = d.cylinder("z", 0.063, 0.0, 0.02)
    m.add(prism("z", 0.02, 0.16, d.rbox(0.05, 0.045, squareness=8.0)))
    m.add(d.cylinder("z", 0.016, 0.16, 0.235, r_end=0.010))
    return m


TOOL_MESHES = {"spindle": spindle, "fluidjet_lance": fluidjet_lance, "qa_head": qa_head}

# --------------------------------------------------------------------------------------------
# The cell: cabin, doors, table and part, tool depot and warehouse, sensor housings.
# --------------------------------------------------------------------------------------------
CABIN_X, CABIN_Y, CABIN_Z = 2.5, 1.8, 2.6  # half-lengths of the interior and its height
WALL = 0.05
DOOR_HEIGHT = 2.1
SLIDING_DOOR_Y = (0.0, 1.2)  # opening in the side walls
HINGED_DOOR_X = (1.0, 2.0)  # |x| range of the two openings in the front wall
TABLE_CENTER = (0.0, 0.5)
TABLE_SIZE = (1.2, 0.8, 0.85)
DEPOT_CENTER = (-2.25, -1.35)
WAREHOUSE_CENTER = (-1.45, -1.60)


def wall_panels_x(x, y0, y1, z0, z1, m):
    """Panel in the plane x = const (outer face outwards), from y0 to y1, z0 to z1."""
    sign = 1.0 if x > 0 else -1.0
    m.add(box((WALL, y1 - y0, z1 - z0), center=(x + sign * WALL / 2, (y0 + y1) / 2, (z0 + z1) / 2)))


def wall_panels_y(y, x0, x1, z0, z1, m):
    sign = 1.0 if y > 0 else -1.0
    m.add(box((x1 - x0, WALL, z1 - z0), center=((x0 + x1) / 2, y + sign * WALL / 2, (z0 + z1) / 2)))


def cabin(d):
    m = Mesh()
    X, Y, Z = CABIN_X, CABIN_Y, CABIN_Z
    wall_panels_y(-Y, -X - WALL, X + WALL, 0, Z, m)  # back wall
    # front wall, with the two hinged-door openings
    a, b = HINGED_DOOR_X
    wall_panels_y(Y, -X - WALL, -b, 0, Z, m)
    wall_panels_y(Y, -a, a, 0, Z, m)
    wall_panels_y(Y, b, X + WALL, 0, Z, m)
    wall_panels_y(Y, -b, -a, DOOR_HEIGHT, Z, m)
    wall_panels_y(Y, a, b, DOOR_HEIGHT, Z, m)
    # side walls, with the sliding-door openings
    y0, y1 = SLIDING_DOOR_Y
    for x in (-X, X):
        wall_panels_x(x, -Y, y0, 0, Z, m)
        wall_panels_x(x, y1, Y, 0, Z, m)
        wall_panels_x(x, y0, y1, DOOR_HEIGHT, Z, m)
    # roof frame: four beams along the top edges (the roof itself is open)
    for y in (-Y, Y):
        m.add(box((2 * X + 2 * WALL, 0.08, 0.08), center=(0, y, Z + 0.04)))
    for x in (-X, X):
        m.add(box((0.08, 2 * Y + 2 * WALL, 0.08), center=(x, 0, Z + 0.04)))
    return m


def baseplate(d):  # rigid baseplate under the cell (#1), top face at z = 0
    return box((2 * CABIN_X + 0.3, 2 * CABIN_Y + 0.3, 0.04), center=(0, 0, -0.02))


def sliding_door(d):  # frame at the opening's lower back edge; the panel spans +y
    width = SLIDING_DOOR_Y[1] - SLIDING_DOOR_Y[0]
    # Flush against the wall's outer face and overlapping the opening by 10 cm on each side, so
    # that a closed door seals it (no ray gets through).
    m = box((0.03, width + 0.2, DOOR_HEIGHT + 0.05), center=(0, width / 2, (DOOR_HEIGHT + 0.05) / 2))
    m.add(box((0.05, 0.03, 0.3), center=(0.02, width - 0.05, 1.05)))  # handle
    return m


def hinged_door(d):  # frame on the hinge axis; the panel spans +x when closed
    width = HINGED_DOOR_X[1] - HINGED_DOOR_X[0]
    m = box((width, 0.03, DOOR_HEIGHT), center=(width / 2, 0, DOOR_HEIGHT / 2))  # no gap: a closed door seals
    m.add(box((0.03, 0.05, 0.25), center=(width - 0.08, 0.03, 1.05)))  # handle
    return m


def working_table(d):
    sx, sy, h = TABLE_SIZE
    m = box((sx, sy, 0.05), center=(0, 0, h - 0.025))
    for ix in (-1, 1):
        for iy in (-1, 1):
            m.add(box((0.06, 0.06, h - 0.05), center=(ix * (sx / 2 - 0.05), iy * (sy / 2 - 0.05), (h - 0.05) / 2)))
    m.add(box((sx - 0.1, sy - 0.1, 0.03), center=(0, 0, 0.15)))  # lower shelf
    return m


def part(d):  # the workpiece: a curved mould insert on a fixture plate
    m = box((0.50, 0.35, 0.02), center=(0, 0, 0.01))
    n = 12
    for i in range(n):  # a ridge with a cosine crown, built from slabs
        x0 = -0.2 + 0.4 * i / n
        x1 = -0.2 + 0.4 * (i + 1) / n
        h = 0.03 + 0.05 * math.cos(math.pi * ((x0 + x1) / 2) / 0.4)
        m.add(box((x1 - x0, 0.25, h), center=((x0 + x1) / 2, 0, 0.02 + h / 2)))
    return m


DEPOT_HEIGHT = 1.05
DEPOT_SLOTS = {"spindle": -0.28, "fluidjet_lance": 0.0, "qa_head": 0.28}  # y in the depot frame


def tool_depot(d):  # stand with three forks; tools hang mount-up at DEPOT_HEIGHT
    m = box((0.40, 0.90, 0.04), center=(0, 0, 0.02))
    m.add(box((0.08, 0.08, DEPOT_HEIGHT), center=(-0.15, 0, DEPOT_HEIGHT / 2)))
    m.add(box((0.40, 0.86, 0.03), center=(0, 0, DEPOT_HEIGHT - 0.015)))
    return m


def tool_warehouse(d):  # shelf with AF tool holders
    m = Mesh()
    w, dp, h = 0.70, 0.35, 1.2
    for x in (-w / 2, w / 2):
        m.add(box((0.03, dp, h), center=(x, 0, h / 2)))
    for z in (0.05, 0.45, 0.85, 1.2):
        m.add(box((w, dp, 0.02), center=(0, 0, z)))
    for i in range(5):
        for z in (0.46, 0.86):
            m.add(d.cylinder("z", 0.03, z, z + 0.08, at=(-0.26 + 0.13 * i, 0, 0)))
    return m


def kinect(d):  # Kinect V2 housing; frame = <camera>_link, lens on +x
    m = box((0.066, 0.249, 0.045), center=(-0.033, 0, 0.0))
    m.add(box((0.04, 0.07, 0.03), center=(-0.04, 0, -0.035)))  # mount
    return m


def scanner(d):  # safety laser scanner; frame = scan plane centre
    m = prism("z", -0.12, -0.02, d.rbox(0.07, 0.07, squareness=8.0))
    m.add(d.cylinder("z", 0.05, -0.02, 0.03))
    m.add(d.cylinder("z", 0.045, 0.03, 0.06))
    return m


# --------------------------------------------------------------------------------------------
# URDF text.
# --------------------------------------------------------------------------------------------
MATERIALS = {
    "abb_orange": (0.96, 0.46, 0.10, 1.0),
    "abb_white": (0.90, 0.90, 0.88, 1.0),
    "steel": (0.62, 0.64, 0.66, 1.0),
    "dark_grey": (0.25, 0.26, 0.28, 1.0),
    "black": (0.08, 0.08, 0.08, 1.0),
    "wall_glass": (0.55, 0.70, 0.80, 0.25),
    "door_glass": (0.35, 0.60, 0.75, 0.35),
    "frame_grey": (0.45, 0.47, 0.50, 1.0),
    "table_top": (0.55, 0.48, 0.40, 1.0),
    "part_metal": (0.78, 0.80, 0.84, 1.0),
    "tool_blue": (0.15, 0.35, 0.70, 1.0),
    "scanner_yellow": (0.95, 0.80, 0.10, 1.0),
    "floor": (0.70, 0.70, 0.68, 1.0),
}


def f(x):
    """Fixed formatting that round-trips the numbers and never prints '-0'."""
    s = "%.12g" % x
    return "0" if s == "-0" else s


def vec(v):
    return " ".join(f(x) for x in v)


def origin(xyz=(0, 0, 0), rpy=(0, 0, 0)):
    return '<origin xyz="%s" rpy="%s"/>' % (vec(xyz), vec(rpy))


class Urdf:
    def __init__(self):
        self.lines = []

    def link(self, name, visual=None, collision=None, material=None, comment=None):
        if comment:
            self.lines.append("  <!-- %s -->" % comment)
        if visual is None:
            self.lines.append('  <link name="%s"/>' % name)
            return
        self.lines.append('  <link name="%s">' % name)
        self.lines.append("    <visual>")
        self.lines.append("      " + origin())
        self.lines.append('      <geometry><mesh filename="%s/%s"/></geometry>' % (PACKAGE_URI, visual))
        self.lines.append('      <material name="%s"/>' % material)
        self.lines.append("    </visual>")
        self.lines.append("    <collision>")
        self.lines.append("      " + origin())
        self.lines.append('      <geometry><mesh filename="%s/%s"/></geometry>' % (PACKAGE_URI, collision or visual))
        self.lines.append("    </collision>")
        self.lines.append("  </link>")

    def joint(self, name, jtype, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=None, limit=None):
        self.lines.append('  <joint name="%s" type="%s">' % (name, jtype))
        self.lines.append('    <parent link="%s"/>' % parent)
        self.lines.append('    <child link="%s"/>' % child)
        self.lines.append("    " + origin(xyz, rpy))
        if axis is not None:
            self.lines.append('    <axis xyz="%s"/>' % vec(axis))
        if limit is not None:
            lower, upper, velocity, effort = limit
            self.lines.append('    <limit lower="%s" upper="%s" velocity="%s" effort="%s"/>'
                              % (f(lower), f(upper), f(velocity), f(effort)))
        self.lines.append("  </joint>")


def load_sensors():
    with open(os.path.join(REPO, "config", "sensors.yaml")) as fh:
        return yaml.safe_load(fh)


def generate(out_dir):
    """Writes cell.urdf and meshes/ into out_dir (the urdf/ folder). Returns triangle counts."""
    counts = {}
    meshes_dir = os.path.join(out_dir, "meshes")

    def emit(rel, mesh, name):
        write_stl(os.path.join(meshes_dir, rel), mesh, name)
        counts[rel] = len(mesh.f)

    u = Urdf()
    u.lines.append('<?xml version="1.0"?>')
    u.lines.append("<!-- GENERATED by urdf/generate_cell.py from the geometry there and config/sensors.yaml."
                   " Do not edit: run ./cell generate. -->")
    u.lines.append('<robot name="symplexity_cell">')
    for name, rgba in MATERIALS.items():
        u.lines.append('  <material name="%s"><color rgba="%s"/></material>' % (name, vec(rgba)))

    # World and fixtures.
    u.link("cell", comment="World frame: floor, cabin centre; x along the track, y to the operator side, z up")
    fixtures = [
        ("baseplate", baseplate, "floor", (0, 0, 0)),
        ("cabin", cabin, "wall_glass", (0, 0, 0)),
        ("working_table", working_table, "table_top", (TABLE_CENTER[0], TABLE_CENTER[1], 0)),
        ("tool_depot", tool_depot, "dark_grey", (DEPOT_CENTER[0], DEPOT_CENTER[1], 0)),
        ("tool_warehouse", tool_warehouse, "frame_grey", (WAREHOUSE_CENTER[0], WAREHOUSE_CENTER[1], 0)),
        ("track_base", track_base, "steel", (0, TRACK_Y, 0)),
    ]
    for name, fn, material, xyz in fixtures:
        rel = "cell/%s.stl" % name
        emit(rel, fn(COLLISION), name)
        u.link(name, rel, rel, material)
        u.joint("cell_to_%s" % name, "fixed", "cell", name, xyz)
    emit("cell/part.stl", part(COLLISION), "part")
    u.link("part", "cell/part.stl", "cell/part.stl", "part_metal", comment="Workpiece on the table top")
    u.joint("working_table_to_part", "fixed", "working_table", "part", (0, 0, TABLE_SIZE[2]))

    # Doors. Sliding doors: prismatic along -y (they open towards the back, outside the wall).
    emit("cell/sliding_door.stl", sliding_door(COLLISION), "sliding_door")
    for side, x in (("left", -CABIN_X - WALL - 0.015), ("right", CABIN_X + WALL + 0.015)):
        name = "sliding_door_%s" % side
        u.link(name, "cell/sliding_door.stl", "cell/sliding_door.stl", "door_glass",
               comment="Automatic sliding door in the %s side wall: position 0 closed, 1.2 m open" % side)
        u.joint(name + "_joint", "prismatic", "cell", name, (x, SLIDING_DOOR_Y[0], 0), axis=(0, -1, 0),
                limit=(0.0, SLIDING_DOOR_Y[1] - SLIDING_DOOR_Y[0], 0.5, 200.0))
    # Hinged doors in the front wall: hinge on the outer edge, opening outwards (+y).
    emit("cell/hinged_door.stl", hinged_door(COLLISION), "hinged_door")
    a, b = HINGED_DOOR_X
    for side, hinge_x, yaw, axis in (("left", -b, 0.0, (0, 0, 1)), ("right", b, math.pi, (0, 0, -1))):
        name = "hinged_door_%s" % side
        u.link(name, "cell/hinged_door.stl", "cell/hinged_door.stl", "door_glass",
               comment="Hinged door in the front wall (%s): angle 0 closed, opens outwards to 1.75 rad" % side)
        u.joint(name + "_joint", "revolute", "cell", name, (hinge_x, CABIN_Y + WALL / 2, 0), (0, 0, yaw),
                axis=axis, limit=(0.0, 1.75, 1.0, 200.0))

    # Track and robot.
    emit("cell/track_carriage.stl", track_carriage(COLLISION), "track_carriage")
    u.link("track_carriage", "cell/track_carriage.stl", "cell/track_carriage.stl", "dark_grey",
           comment="Track carriage (the sliding plate), 7th axis")
    half = TRACK_TRAVEL / 2
    u.joint("track_joint", "prismatic", "track_base", "track_carriage", axis=(1, 0, 0),
            limit=(-half, half, TRACK_SPEED, 5000.0))
    u.joint("track_carriage_to_base_link", "fixed", "track_carriage", "base_link", (0, 0, CARRIAGE_TOP))
    names = ["base_link"] + ["link_%d" % i for i in range(1, 7)]
    for name, fn in zip(names, ROBOT_LINKS):
        emit("irb4600/visual/%s.stl" % name, fn(VISUAL), name + " visual")
        emit("irb4600/collision/%s.stl" % name, fn(COLLISION), name + " collision")
        material = "abb_white" if name == "link_6" else "abb_orange"
        u.link(name, "irb4600/visual/%s.stl" % name, "irb4600/collision/%s.stl" % name, material,
               comment="ABB IRB 4600-60/2.05 %s" % name if name == "base_link" else None)
    for name, parent, child, xyz, axis, lo, hi, speed in ROBOT_JOINTS:
        u.joint(name, "revolute", parent, child, xyz, axis=axis,
                limit=(math.radians(lo), math.radians(hi), speed, 5000.0))
    u.link("tool0", comment="Robot flange (ROS-Industrial tool0: z out of the flange)")
    u.joint("link_6_to_tool0", "fixed", "link_6", "tool0", rpy=(0, math.pi / 2, 0))
    emit("tools/ft_sensor.stl", ft_sensor(COLLISION), "ft_sensor")
    u.link("ft_sensor", "tools/ft_sensor.stl", "tools/ft_sensor.stl", "black",
           comment="Force/torque sensor on the flange")
    u.joint("tool0_to_ft_sensor", "fixed", "tool0", "ft_sensor")
    emit("tools/quick_changer.stl", quick_changer(COLLISION), "quick_changer")
    u.link("quick_changer", "tools/quick_changer.stl", "tools/quick_changer.stl", "steel",
           comment="Quick changer (robot side); tool_mount is where a tool's mount face sits")
    u.joint("ft_sensor_to_quick_changer", "fixed", "ft_sensor", "quick_changer", (0, 0, FT_LENGTH))
    u.link("tool_mount")
    u.joint("quick_changer_to_tool_mount", "fixed", "quick_changer", "tool_mount", (0, 0, CHANGER_LENGTH))

    # Tools: parked in the depot. Each hangs from a slot frame through a floating joint, so that
    # robot_state_publisher leaves it alone and the cell (simulator or tool-state publisher)
    # publishes where it is: in its slot, or on tool_mount.
    for tool, tcp in TOOLS.items():
        slot = "depot_slot_%s" % tool
        u.link(slot, comment="Depot slot of the %s: tool mount face up, tool hanging down" % tool)
        u.joint("tool_depot_to_" + slot, "fixed", "tool_depot", slot,
                (0.05, DEPOT_SLOTS[tool], DEPOT_HEIGHT + 0.02), (math.pi, 0, 0))
        rel = "tools/%s.stl" % tool
        emit(rel, TOOL_MESHES[tool](COLLISION), tool)
        u.link(tool, rel, rel, "tool_blue")
        u.joint(slot + "_to_" + tool, "floating", slot, tool)
        u.link(tool + "_tcp")
        u.joint(tool + "_to_tcp", "fixed", tool, tool + "_tcp", (0, 0, tcp))

    # Sensors, from config/sensors.yaml.
    sensors = load_sensors()
    emit("sensors/kinect_v2.stl", kinect(COLLISION), "kinect_v2")
    for cam, cfg in sensors["cameras"].items():
        u.link(cam + "_link", "sensors/kinect_v2.stl", "sensors/kinect_v2.stl", "black",
               comment="Kinect V2 %s (%s)" % (cam, cfg["role"]))
        u.joint(cam + "_joint", "fixed", "cell", cam + "_link", cfg["xyz"], cfg["rpy"])
        u.link(cam + "_depth_optical_frame")
        u.joint(cam + "_optical_joint", "fixed", cam + "_link", cam + "_depth_optical_frame",
                rpy=(-math.pi / 2, 0, -math.pi / 2))
        # The stock Kinect V2 driver's name for the same frame (iai_kinect2's kinect2_bridge with
        # base_name = the camera's name): its depth images are stamped in <base>_ir_optical_frame.
        u.link(cam + "_ir_optical_frame",
               comment="kinect2_bridge's frame of %s's depth (launch/hardware.launch): the depth optical frame" % cam)
        u.joint(cam + "_ir_optical_joint", "fixed", cam + "_depth_optical_frame", cam + "_ir_optical_frame")
    emit("sensors/safety_scanner.stl", scanner(COLLISION), "safety_scanner")
    for name, cfg in sensors["scanners"].items():
        u.link(name + "_link", "sensors/safety_scanner.stl", "sensors/safety_scanner.stl", "scanner_yellow",
               comment="Safety laser scanner %s: scan plane = x-y plane of this frame" % name)
        u.joint(name + "_joint", "fixed", "cell", name + "_link", cfg["xyz"], cfg["rpy"])
        # The frame a stock safety-scanner driver stamps its scans in (sick_safetyscanners'
        # ~frame_id, set per device in its namespace; launch/hardware.launch): the scan plane.
        u.link(name + "_scan", comment="%s's driver frame (launch/hardware.launch): the scan plane" % name)
        u.joint(name + "_scan_joint", "fixed", name + "_link", name + "_scan")

    u.lines.append("</robot>")
    with open(os.path.join(out_dir, "cell.urdf"), "w") as fh:
        fh.write("\n".join(u.lines) + "\n")
    return counts


def compare_trees(a, b):
    diffs = []
    for root, _, files in os.walk(a):
        for name in files:
            pa = os.path.join(root, name)
            pb = os.path.join(b, os.path.relpath(pa, a))
            if not os.path.exists(pb) or not filecmp.cmp(pa, pb, shallow=False):
                diffs.append(os.path.relpath(pa, a))
    return diffs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="regenerate into a temporary folder and fail if urdf/ differs")
    parser.add_argument("--out", default=HERE, help="output folder (default: urdf/)")
    args = parser.parse_args()
    if args.check:
        tmp = tempfile.mkdtemp(prefix="cell_urdf_")
        try:
            generate(tmp)
            diffs = compare_trees(tmp, HERE)
            if diffs:
                print("generate_cell.py --check: committed output is stale: %s (run ./cell generate)"
                      % ", ".join(sorted(diffs)))
                return 1
            print("generate_cell.py --check: urdf/ is current")
            return 0
        finally:
            shutil.rmtree(tmp)
    if os.path.abspath(args.out) == HERE:
        shutil.rmtree(os.path.join(HERE, "meshes"), ignore_errors=True)
    counts = generate(args.out)
    robot = sum(n for rel, n in counts.items() if rel.startswith("irb4600/collision/"))
    robot_visual = sum(n for rel, n in counts.items() if rel.startswith("irb4600/visual/"))
    print("wrote %d meshes; robot triangles: %d collision/render, %d visual"
          % (len(counts), robot, robot_visual))
    return 0


if __name__ == "__main__":
    sys.exit(main())
