#!/usr/bin/env python3
"""Generate this project's own Fetch link meshes (ASCII PLY).

Every mesh is built here from simple parametric solids (bevelled prisms with
circular, elliptic, rounded-rectangle or two-circle-hull cross sections); no
external mesh data is read. Each link's axis-aligned bounding box in its link
frame is made equal to the bounding box of the real Fetch link (the numbers
are the "mesh bounding boxes" table of the project's Fetch spec); the fingers
instead follow the benchmark's finger collision box (7.7 x 1.4 x 2.7 cm).

Two files per link are written:
  fetch/visual/<link>.ply     smooth-shaded shape (vertices with normals),
                              triangles, counter-clockwise outward winding
  fetch/collision/<link>.ply  one convex hull (vertices, triangles), at most
                              48 vertices, same bounding box

PLY, not OBJ: assimp's OBJ reader fills a fresh 16 MB buffer for every file,
which made reading the 34 meshes cost about 0.15 s of every process that
builds a Fetch; its PLY reader takes about 0.01 s for the same meshes (the
loaded vertices and triangles are the same, bit for bit).

Usage:  python3 meshes/make_meshes.py            (writes next to this script)
        python3 meshes/make_meshes.py --check    (only verifies, writes nothing)

Standard library only; the output is deterministic (running it again
reproduces the files byte for byte).
"""

import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
OUT_DIR = os.path.join(HERE, "fetch")

MAX_VISUAL_TRIS = 600
MAX_TOTAL_VISUAL_TRIS = 8000
MAX_COLLISION_VERTS = 48
BBOX_TOL = 1e-6  # metres (the requirement is 1 mm; we hit it exactly)

# --------------------------------------------------------------------------
# Target bounding boxes in the link frame: (min xyz, max xyz).
# Fingers: the benchmark's collision pad (half-sizes 0.0385 x 0.007 x 0.0135)
# centred at y = -/+0.007525 in the r/l finger frame (see robots/fetch.urdf).
# --------------------------------------------------------------------------
FINGER_HX, FINGER_HY, FINGER_HZ = 0.0385, 0.007, 0.0135
FINGER_CY = 0.007525  # |pad centre y| in the finger link frame

TARGET_BBOX = {
    "base_link": ((-0.2869, -0.2641, 0.0000), (0.2864, 0.2641, 0.3589)),
    "torso_lift_link": ((-0.1852, -0.1708, 0.0285), (0.1716, 0.1708, 0.6030)),
    "torso_fixed_link": ((-0.1683, -0.1553, -0.0186), (-0.0321, 0.1553, 0.4433)),
    "head_pan_link": ((-0.1249, -0.1430, -0.0030), (0.1975, 0.1430, 0.1130)),
    "head_tilt_link": ((-0.0550, -0.1050, -0.0550), (0.0550, 0.1050, 0.0550)),
    "shoulder_pan_link": ((-0.0520, -0.0745, -0.0480), (0.1775, 0.0520, 0.1205)),
    "shoulder_lift_link": ((-0.0600, -0.0520, -0.0597), (0.1720, 0.0705, 0.0597)),
    "upperarm_roll_link": ((-0.0480, -0.0705, -0.0520), (0.1850, 0.0520, 0.0520)),
    "elbow_flex_link": ((-0.0520, -0.0520, -0.0520), (0.1660, 0.0705, 0.0520)),
    "forearm_roll_link": ((-0.0320, -0.0870, -0.0520), (0.1765, 0.0520, 0.0520)),
    "wrist_flex_link": ((-0.0520, -0.0540, -0.0520), (0.1165, 0.0670, 0.0520)),
    "wrist_roll_link": ((-0.0230, -0.0519, -0.0520), (0.0195, 0.0519, 0.0520)),
    "gripper_link": ((-0.1540, -0.0630, -0.0399), (-0.0320, 0.0630, 0.0396)),
    "estop_link": ((-0.0174, -0.0239, -0.0145), (0.0214, 0.0174, 0.0288)),
    "laser_link": ((-0.0473, -0.0189, 0.0349), (0.0281, 0.0189, 0.0617)),
    "r_gripper_finger_link": (
        (-FINGER_HX, -FINGER_CY - FINGER_HY, -FINGER_HZ),
        (FINGER_HX, -FINGER_CY + FINGER_HY, FINGER_HZ)),
    "l_gripper_finger_link": (
        (-FINGER_HX, FINGER_CY - FINGER_HY, -FINGER_HZ),
        (FINGER_HX, FINGER_CY + FINGER_HY, FINGER_HZ)),
}

LINKS = list(TARGET_BBOX.keys())

# --------------------------------------------------------------------------
# Small vector helpers
# --------------------------------------------------------------------------


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


def unit(a):
    n = norm(a)
    return (a[0] / n, a[1] / n, a[2] / n)


def unit2(u, v):
    n = math.hypot(u, v)
    return (u / n, v / n)


# --------------------------------------------------------------------------
# 2-D cross sections ("profiles").  A profile is a function of an inset
# distance c >= 0 returning a closed, convex, counter-clockwise polygon as a
# list of (u, v, nu, nv): point and outward unit normal of the smooth curve it
# samples.  The sample angles always include the axis directions, so the
# polygon's bounding box is exactly the curve's.
# --------------------------------------------------------------------------

HALF_PI = 0.5 * math.pi
TWO_PI = 2.0 * math.pi


def _arc_angles(a0, a1, n_full):
    """Sample angles from a0 to a1 (a1 > a0) with about n_full per turn,
    inserting every multiple of pi/2 that falls strictly inside."""
    span = a1 - a0
    segs = max(1, int(math.ceil(span / (TWO_PI / n_full) - 1e-9)))
    angles = [a0 + span * j / segs for j in range(segs + 1)]
    k0 = int(math.floor(a0 / HALF_PI)) + 1
    k = k0
    while k * HALF_PI < a1 - 1e-9:
        a = k * HALF_PI
        if a > a0 + 1e-9 and all(abs(a - b) > 1e-6 for b in angles):
            angles.append(a)
        k += 1
    angles.sort()
    return angles


def prof_arcs(arcs, n_full):
    """Tangent-continuous convex outline made of circular arcs joined by
    straight segments. arcs: list of (cu, cv, r, a0, a1), CCW order; the
    inset shrinks each radius."""
    sampled = [(cu, cv, r, _arc_angles(a0, a1, n_full))
               for (cu, cv, r, a0, a1) in arcs]

    def f(c):
        pts = []
        for cu, cv, r, angles in sampled:
            rr = max(r - c, 0.0)
            for a in angles:
                ca, sa = math.cos(a), math.sin(a)
                pts.append((cu + rr * ca, cv + rr * sa, ca, sa))
        return pts
    return f


def prof_circle(cu, cv, r, n):
    return prof_arcs([(cu, cv, r, 0.0, TWO_PI - TWO_PI / n)], n)


def prof_ellipse(cu, cv, a, b, n, u_max=None):
    """Ellipse with semi-axes a (u) and b (v); optional cut u <= u_max
    (applied to the un-inset ellipse and kept at the same place)."""
    angles = [TWO_PI * k / n for k in range(n)]

    def f(c):
        aa, bb = a - c, b - c
        pts = []
        for t in angles:
            ct, st = math.cos(t), math.sin(t)
            u, v = cu + aa * ct, cv + bb * st
            nu, nv = unit2(bb * ct, aa * st)
            if u_max is not None and u > u_max - c:
                u, nu, nv = u_max - c, 1.0, 0.0
            pts.append((u, v, nu, nv))
        return pts
    return f


def prof_rrect(u0, u1, v0, v1, r, k):
    """Rounded rectangle; r is one radius or four (corners at (u1,v0),
    (u1,v1), (u0,v1), (u0,v0)); k segments per 90 degree corner."""
    if not isinstance(r, (tuple, list)):
        r = (r, r, r, r)
    arcs = [(u1 - r[0], v0 + r[0], r[0], -HALF_PI, 0.0),
            (u1 - r[1], v1 - r[1], r[1], 0.0, HALF_PI),
            (u0 + r[2], v1 - r[2], r[2], HALF_PI, math.pi),
            (u0 + r[3], v0 + r[3], r[3], math.pi, 1.5 * math.pi)]
    return prof_arcs(arcs, 4 * k)


def prof_two_circles(c1, r1, c2, r2, n):
    """Convex hull of two circles (a 'bone' / stadium outline)."""
    du, dv = c2[0] - c1[0], c2[1] - c1[1]
    d = math.hypot(du, dv)
    phi = math.atan2(dv, du)
    alpha = math.acos((r1 - r2) / d)
    arcs = [(c2[0], c2[1], r2, phi - alpha, phi + alpha),
            (c1[0], c1[1], r1, phi + alpha, phi + TWO_PI - alpha)]
    return prof_arcs(arcs, n)


# --------------------------------------------------------------------------
# Solids
# --------------------------------------------------------------------------

AXES = {
    # axis: (index of t, index of u, index of v); u x v = axis
    "x": (0, 1, 2),
    "y": (1, 2, 0),
    "z": (2, 0, 1),
}


def _to3(axis, t, u, v):
    it, iu, iv = AXES[axis]
    p = [0.0, 0.0, 0.0]
    p[it], p[iu], p[iv] = t, u, v
    return tuple(p)


class Mesh:
    def __init__(self):
        self.v = []   # positions
        self.n = []   # per-vertex normals (visual meshes)
        self.f = []   # triangles (indices into v)

    def add(self, other):
        off = len(self.v)
        self.v.extend(other.v)
        self.n.extend(other.n)
        self.f.extend([(a + off, b + off, c + off) for (a, b, c) in other.f])

    def tri(self, a, b, c):
        # drop zero-area triangles (they occur where an inset collapses a
        # rounded corner to a point); this leaves no crack
        ar = norm(cross(sub(self.v[b], self.v[a]), sub(self.v[c], self.v[a])))
        if ar > 1e-12:
            self.f.append((a, b, c))


def prism(axis, t0, t1, prof, b0=0.0, b1=0.0, nb=2, cap0=True, cap1=True):
    """Extrude a profile along `axis` from t0 to t1. The ends get a rounded
    edge of radius b0 / b1 sampled with nb steps (nb = 1: a chamfer);
    normals are the analytic ones of the rounded solid."""
    ax = _to3(axis, 1.0, 0.0, 0.0)
    rings = []  # (t, inset, wa, wr): normal = wa * axis + wr * profile normal
    if b0 > 0 and nb > 0:
        for j in range(nb + 1):
            th = HALF_PI * j / nb
            rings.append((t0 + b0 * (1 - math.cos(th)), b0 * (1 - math.sin(th)),
                          -math.cos(th), math.sin(th)))
    else:
        rings.append((t0, 0.0, 0.0, 1.0))
    if b1 > 0 and nb > 0:
        for j in range(nb, -1, -1):
            th = HALF_PI * j / nb
            rings.append((t1 - b1 * (1 - math.cos(th)), b1 * (1 - math.sin(th)),
                          math.cos(th), math.sin(th)))
    else:
        rings.append((t1, 0.0, 0.0, 1.0))

    m = Mesh()
    ring_idx = []
    npts = None
    for (t, c, wa, wr) in rings:
        pts = prof(c)
        if npts is None:
            npts = len(pts)
        assert len(pts) == npts
        idx = []
        for (u, v, nu, nv) in pts:
            idx.append(len(m.v))
            m.v.append(_to3(axis, t, u, v))
            rn = _to3(axis, 0.0, nu, nv)
            m.n.append(unit((wa * ax[0] + wr * rn[0],
                             wa * ax[1] + wr * rn[1],
                             wa * ax[2] + wr * rn[2])))
        ring_idx.append(idx)
    for i in range(len(rings) - 1):
        A, B = ring_idx[i], ring_idx[i + 1]
        for k in range(npts):
            k1 = (k + 1) % npts
            m.tri(A[k], A[k1], B[k1])
            m.tri(A[k], B[k1], B[k])
    for end, want in ((0, cap0), (len(rings) - 1, cap1)):
        if not want:
            continue
        t, c = rings[end][0], rings[end][1]
        sign = -1.0 if end == 0 else 1.0
        base = len(m.v)
        for (u, v, nu, nv) in prof(c):
            m.v.append(_to3(axis, t, u, v))
            m.n.append((sign * ax[0], sign * ax[1], sign * ax[2]))
        for k in range(1, npts - 1):
            if end == 0:
                m.tri(base, base + k + 1, base + k)
            else:
                m.tri(base, base + k, base + k + 1)
    m.closed = cap0 and cap1
    return m


# --------------------------------------------------------------------------
# Link designs.  Each returns a list of solids; `fine` selects the visual
# resolution, otherwise a coarse point cloud for the convex collision hull.
# Coordinates are in the link frame (metres).
# --------------------------------------------------------------------------


def design(link, fine, level=0):
    """level (collision only): 0 keeps chamfers, 1 drops them."""
    N = 24 if fine else 8        # samples per full circle for arm tubes
    K = 3 if fine else 1         # segments per rounded-rectangle corner
    NB = 2 if fine else (1 if level == 0 else 0)   # steps per rounded edge
    P = []

    def add(*a, **kw):
        kw["nb"] = kw.get("nb", NB) if fine else min(kw.get("nb", NB), NB)
        P.append(prism(*a, **kw))

    if link == "base_link":
        # Round mobile base with a front window for the laser scanner.
        cx, a, b = -0.00025, 0.28665, 0.2641
        n = 32 if fine else 12
        if fine:
            add("z", 0.0, 0.215, prof_ellipse(cx, 0, a, b, n), b0=0.02)
            add("z", 0.215, 0.262, prof_ellipse(cx, 0, a, b, n, u_max=0.20),
                cap0=False, cap1=False)
            add("z", 0.262, 0.3589, prof_ellipse(cx, 0, a, b, n), b1=0.03)
        else:
            add("z", 0.0, 0.3589, prof_ellipse(cx, 0, a, b, n), b1=0.03)

    elif link == "torso_fixed_link":
        # Fixed back column (mostly inside the lift shell at torso height 0).
        add("z", -0.0186, 0.4433,
            prof_rrect(-0.1683, -0.0321, -0.1553, 0.1553, 0.03, K), b1=0.01, nb=1)

    elif link == "torso_lift_link":
        # Torso column, the shoulder mount in front, a neck block on top.
        add("z", 0.0285, 0.603,
            prof_rrect(-0.1852, -0.015, -0.1708, 0.1708, 0.045, K), b1=0.02)
        add("z", 0.20, 0.30,
            prof_rrect(-0.03, 0.1716, -0.075, 0.075, 0.035, K), b0=0.012, b1=0.012)
        add("z", 0.55, 0.603, prof_rrect(-0.05, 0.09, -0.06, 0.06, 0.025, K),
            b1=0.005, nb=1, cap0=False)

    elif link == "head_pan_link":
        # Head shell with two cheeks carrying the tilting sensor head.
        add("z", -0.003, 0.113,
            prof_rrect(-0.1249, 0.0875, -0.143, 0.143, 0.06, 4 if fine else 1),
            b0=0.01, b1=0.03, nb=NB)
        pivot, r = (0.058, 0.14253), 0.1975 - 0.14253   # (z, x)
        cheek = prof_two_circles((0.055, 0.05), 0.05, pivot, r, 12 if fine else 8)
        add("y", 0.110, 0.143, cheek, b0=0.004, b1=0.004, nb=1)
        add("y", -0.143, -0.110, cheek, b0=0.004, b1=0.004, nb=1)

    elif link == "head_tilt_link":
        # Sensor head: rounded box with two camera lenses in front.
        add("y", -0.105, 0.105,
            prof_rrect(-0.055, 0.055, -0.055, 0.048, 0.02, K), b0=0.02, b1=0.02)
        for y in (0.02, 0.045):
            add("x", 0.04, 0.055, prof_circle(y, 0.0225, 0.009, 12 if fine else 8),
                b1=0.002, nb=1, cap0=False)

    elif link == "shoulder_pan_link":
        # Turntable on the pan axis and the side bracket that carries the
        # shoulder-lift motor (axis y through (0.117, 0, 0.06)).
        add("z", -0.048, 0.02, prof_circle(0.0, 0.0, 0.052, N), b1=0.01)
        bracket = prof_two_circles((0.0, 0.0), 0.045, (0.06, 0.117), 0.0605,
                                   N)  # (z, x)
        add("y", -0.0745, -0.047, bracket, b0=0.006, b1=0.003, nb=1)

    elif link == "shoulder_lift_link":
        add("y", -0.045, 0.0705, prof_ellipse(0.0, 0.0, 0.0597, 0.060, N),
            b0=0.006, b1=0.008, nb=1)
        add("x", 0.0, 0.172, prof_circle(0.0, 0.0, 0.052, N), b1=0.006, nb=1,
            cap0=False)

    elif link == "upperarm_roll_link":
        add("x", -0.048, 0.133, prof_circle(0.0, 0.0, 0.052, N), b0=0.006, nb=1)
        add("y", -0.0705, -0.047, prof_circle(0.0, 0.133, 0.052, N), b0=0.006,
            b1=0.002, nb=1)

    elif link == "elbow_flex_link":
        add("y", -0.045, 0.0705, prof_circle(0.0, 0.0, 0.052, N), b0=0.004,
            b1=0.008, nb=1)
        add("x", 0.0, 0.166, prof_circle(0.0, 0.0, 0.052, N), b1=0.006, nb=1,
            cap0=False)

    elif link == "forearm_roll_link":
        add("x", -0.032, 0.1245, prof_circle(0.0, 0.0, 0.052, N), b0=0.006, nb=1)
        add("y", -0.0705, -0.047, prof_circle(0.0, 0.1245, 0.052, N), b0=0.006,
            b1=0.002, nb=1)
        # side motor housing (the link's centre of mass lies towards -y)
        add("x", 0.01, 0.10, prof_rrect(-0.087, -0.03, -0.04, 0.04, 0.015, K),
            b0=0.008, b1=0.008, nb=1)

    elif link == "wrist_flex_link":
        add("y", -0.045, 0.067, prof_circle(0.0, 0.0, 0.052, N), b0=0.004,
            b1=0.008, nb=1)
        add("x", 0.0, 0.1165, prof_ellipse(0.0, 0.0, 0.054, 0.052, N), b1=0.006,
            nb=1, cap0=False)

    elif link == "wrist_roll_link":
        add("x", -0.023, 0.0195, prof_ellipse(0.0, 0.0, 0.0519, 0.052, N),
            b0=0.005, b1=0.005)

    elif link == "gripper_link":
        # Mounting flange and the palm housing behind the fingers.
        add("x", -0.154, -0.12, prof_circle(0.0, 0.0, 0.035, N), b0=0.004, nb=1,
            cap1=not fine)
        add("x", -0.125, -0.032,
            prof_rrect(-0.063, 0.063, -0.0399, 0.0396, 0.015, K), b0=0.008, b1=0.008)

    elif link in ("r_gripper_finger_link", "l_gripper_finger_link"):
        (x0, y0, z0), (x1, y1, z1) = TARGET_BBOX[link]
        if fine:
            add("x", x0, x1, prof_rrect(y0, y1, z0, z1, 0.002, 2), b0=0.002,
                b1=0.002, nb=1)
        else:   # the collision pad is exactly the box
            add("x", x0, x1, prof_rrect(y0, y1, z0, z1, 0.0, 1))

    elif link == "estop_link":
        # Emergency-stop: collar (inside the base shell) and the red button,
        # which points along -z of the link (outwards from the base).
        cu, cv, a, b = 0.002, -0.00325, 0.0194, 0.02065
        add("z", -0.004, 0.0288, prof_ellipse(cu, cv, a, b, 20 if fine else 8),
            b0=0.002, nb=1)
        add("z", -0.0145, -0.003, prof_circle(cu, cv, 0.0135, 20 if fine else 8),
            b0=0.004, cap1=False)

    elif link == "laser_link":
        # Scanner body with a rounded front (+x).
        add("z", 0.0349, 0.0617,
            prof_rrect(-0.0473, 0.0281, -0.0189, 0.0189,
                       (0.0185, 0.0185, 0.006, 0.006), 4 if fine else 1),
            b0=0.003, b1=0.003, nb=1)
    else:
        raise KeyError(link)
    return P


# --------------------------------------------------------------------------
# 3-D convex hull (incremental), for the collision meshes
# --------------------------------------------------------------------------


def convex_hull(points, eps=1e-9):
    pts = sorted(set((round(p[0], 9), round(p[1], 9), round(p[2], 9))
                     for p in points))
    n = len(pts)
    assert n >= 4

    def plane(a, b, c):
        nrm = cross(sub(pts[b], pts[a]), sub(pts[c], pts[a]))
        nrm = unit(nrm)
        return nrm, dot(nrm, pts[a])

    i0 = 0
    i1 = max(range(n), key=lambda i: (norm(sub(pts[i], pts[i0])), -i))

    def line_dist(i):
        return norm(cross(sub(pts[i], pts[i0]), sub(pts[i1], pts[i0])))
    i2 = max(range(n), key=lambda i: (line_dist(i), -i))
    nrm0, d0 = plane(i0, i1, i2)
    i3 = max(range(n), key=lambda i: (abs(dot(nrm0, pts[i]) - d0), -i))
    assert abs(dot(nrm0, pts[i3]) - d0) > 1e-6, "degenerate point set"
    centre = tuple(sum(pts[i][k] for i in (i0, i1, i2, i3)) / 4.0
                   for k in range(3))

    faces = []   # (a, b, c, normal, d)

    def make(a, b, c):
        nrm, d = plane(a, b, c)
        if dot(nrm, centre) - d > 0:
            a, b = b, a
            nrm, d = plane(a, b, c)
        return (a, b, c, nrm, d)

    for tri in ((i0, i1, i2), (i0, i1, i3), (i0, i2, i3), (i1, i2, i3)):
        faces.append(make(*tri))
    for p in range(n):
        if p in (i0, i1, i2, i3):
            continue
        vis = [f for f in faces if dot(f[3], pts[p]) - f[4] > eps]
        if not vis:
            continue
        edges = set()
        for f in vis:
            for e in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])):
                edges.add(e)
        horizon = [e for f in vis
                   for e in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0]))
                   if (e[1], e[0]) not in edges]
        vis_ids = set(id(f) for f in vis)
        faces = [f for f in faces if id(f) not in vis_ids]
        for (a, b) in horizon:
            nrm, d = plane(a, b, p)
            faces.append((a, b, p, nrm, d))
    used = sorted(set(i for f in faces for i in f[:3]))
    remap = {i: k for k, i in enumerate(used)}
    m = Mesh()
    m.v = [pts[i] for i in used]
    m.f = [(remap[f[0]], remap[f[1]], remap[f[2]]) for f in faces]
    # convexity / orientation check
    for f in faces:
        for q in m.v:
            assert dot(f[3], q) - f[4] < 1e-7, "hull not convex"
    return m


# --------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------


def fmt(x):
    s = "%.6f" % x
    if s == "-0.000000":
        s = "0.000000"
    return s


def signed_volume(m):
    vol = 0.0
    for a, b, c in m.f:
        vol += dot(m.v[a], cross(m.v[b], m.v[c])) / 6.0
    return vol


def write_ply(path, link, kind, m, normals):
    """An ASCII PLY file: the vertices in the order the triangles first use them
    (with the normals: one vertex per position and normal), then the triangles."""
    if normals:
        def key_of(i):
            nn = tuple(("%.4f" % c).replace("-0.0000", "0.0000") for c in m.n[i])
            return (fmt(m.v[i][0]), fmt(m.v[i][1]), fmt(m.v[i][2])) + nn
    else:
        def key_of(i):
            return (fmt(m.v[i][0]), fmt(m.v[i][1]), fmt(m.v[i][2]))
    index = {}
    vertices = []
    faces = []
    for face in m.f:
        corners = []
        for i in face:
            key = key_of(i)
            if key not in index:
                index[key] = len(vertices)
                vertices.append(key)
            corners.append(index[key])
        faces.append(corners)
    lines = ["ply", "format ascii 1.0",
             "comment %s mesh of Fetch %s -- this project's own work," % (kind, link),
             "comment generated by meshes/make_meshes.py (do not edit by hand).",
             "comment Link frame, metres; triangles, counter-clockwise outward.",
             "element vertex %d" % len(vertices),
             "property float x", "property float y", "property float z"]
    if normals:
        lines += ["property float nx", "property float ny", "property float nz"]
    lines += ["element face %d" % len(faces),
              "property list uchar int vertex_indices", "end_header"]
    for key in vertices:
        lines.append(" ".join(key))
    for a, b, c in faces:
        lines.append("3 %d %d %d" % (a, b, c))
    text = "\n".join(lines) + "\n"
    return path, text


def bbox(vs):
    return (tuple(min(p[k] for p in vs) for k in range(3)),
            tuple(max(p[k] for p in vs) for k in range(3)))


def rounded(m):
    m.v = [tuple(float(fmt(c)) for c in p) for p in m.v]
    return m


def build(link):
    target = TARGET_BBOX[link]

    vis = Mesh()
    for part in design(link, True):
        if part.closed:
            assert signed_volume(part) > 0, "%s: inward solid" % link
        for a, b, c in part.f:   # winding agrees with the normals
            fn = cross(sub(part.v[b], part.v[a]), sub(part.v[c], part.v[a]))
            assert dot(fn, part.n[a]) + dot(fn, part.n[b]) + dot(fn, part.n[c]) > 0, \
                "%s: face against its normals" % link
        vis.add(part)
    rounded(vis)

    for level in (0, 1):
        pts = []
        for part in design(link, False, level):
            pts.extend(part.v)
        col = rounded(convex_hull(pts))
        if len(col.v) <= MAX_COLLISION_VERTS:
            break

    for kind, m in (("visual", vis), ("collision", col)):
        lo, hi = bbox(m.v)
        for k in range(3):
            assert abs(lo[k] - target[0][k]) <= BBOX_TOL + 1e-9 and \
                abs(hi[k] - target[1][k]) <= BBOX_TOL + 1e-9, \
                "%s %s bbox %s %s != %s" % (link, kind, lo, hi, target)
    assert len(vis.f) <= MAX_VISUAL_TRIS, "%s: %d triangles" % (link, len(vis.f))
    assert len(col.v) <= MAX_COLLISION_VERTS, "%s: %d hull vertices" % (link, len(col.v))
    assert signed_volume(col) > 0
    return vis, col


def main(argv):
    check_only = "--check" in argv
    outputs = []
    rows = []
    total = 0
    for link in LINKS:
        vis, col = build(link)
        total += len(vis.f)
        outputs.append(write_ply(os.path.join(OUT_DIR, "visual", link + ".ply"),
                                 link, "visual", vis, True))
        outputs.append(write_ply(os.path.join(OUT_DIR, "collision", link + ".ply"),
                                 link, "collision (convex)", col, False))
        lo, hi = bbox(vis.v)
        rows.append((link, lo, hi, len(vis.f), len(col.v), len(col.f)))
    assert total <= MAX_TOTAL_VISUAL_TRIS, "total %d triangles" % total

    print("%-22s %-27s %-27s %6s %6s %6s" % (
        "link", "bbox min (x y z)", "bbox max (x y z)", "v.tri", "c.vert", "c.tri"))
    for link, lo, hi, nt, cv, ct in rows:
        print("%-22s %-27s %-27s %6d %6d %6d" % (
            link, " ".join("%8.4f" % c for c in lo),
            " ".join("%8.4f" % c for c in hi), nt, cv, ct))
    print("total visual triangles: %d" % total)
    print("(visual and collision boxes are identical and match the targets "
          "to %.0e m)" % BBOX_TOL)

    stale = 0
    for path, text in outputs:
        old = None
        if os.path.exists(path):
            with open(path, "r") as fh:
                old = fh.read()
        if old != text:
            stale += 1
            if not check_only:
                os.makedirs(os.path.dirname(path), exist_ok=True)
                with open(path, "w", newline="\n") as fh:
                    fh.write(text)
    if check_only:
        print("%d of %d files differ from the generator" % (stale, len(outputs)))
        return 1 if stale else 0
    print("wrote %d files (%d changed) under %s" % (
        len(outputs), stale, os.path.relpath(OUT_DIR, os.getcwd())))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
