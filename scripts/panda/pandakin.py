"""Pure-Python (no numpy) helpers for the recede Panda description scripts.

URDF parsing (xml.etree), homogeneous transforms as 4x4 nested lists, forward kinematics of a
serial/tree URDF, OBJ vertex/face parsing, and point/segment/capsule geometry.
"""
import math
import os
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
CONFIG_DIR = os.path.join(REPO, "configs", "robots", "panda")
REFERENCE_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "data", "panda_reference")  # MotionBenchMaker/VAMP model

# --------------------------------------------------------------------------------------------
# small linear algebra on lists
# --------------------------------------------------------------------------------------------


def identity():
    return [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]


def matmul(A, B):
    return [[A[i][0] * B[0][j] + A[i][1] * B[1][j] + A[i][2] * B[2][j] + A[i][3] * B[3][j]
             for j in range(4)] for i in range(4)]


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def mat3mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def rpy_matrix(r, p, y):
    """URDF convention: R = Rz(yaw) * Ry(pitch) * Rx(roll)."""
    return mat3mul(rot_z(y), mat3mul(rot_y(p), rot_x(r)))


def transform(R, t):
    return [[R[0][0], R[0][1], R[0][2], t[0]], [R[1][0], R[1][1], R[1][2], t[1]],
            [R[2][0], R[2][1], R[2][2], t[2]], [0.0, 0.0, 0.0, 1.0]]


def origin_matrix(xyz, rpy):
    return transform(rpy_matrix(*rpy), xyz)


def axis_angle(axis, q):
    x, y, z = axis
    n = math.sqrt(x * x + y * y + z * z)
    x, y, z = x / n, y / n, z / n
    c, s = math.cos(q), math.sin(q)
    C = 1.0 - c
    return [[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]


def apply(T, p):
    return (T[0][0] * p[0] + T[0][1] * p[1] + T[0][2] * p[2] + T[0][3],
            T[1][0] * p[0] + T[1][1] * p[1] + T[1][2] * p[2] + T[1][3],
            T[2][0] * p[0] + T[2][1] * p[1] + T[2][2] * p[2] + T[2][3])


def apply_rot(T, v):
    return (T[0][0] * v[0] + T[0][1] * v[1] + T[0][2] * v[2],
            T[1][0] * v[0] + T[1][1] * v[1] + T[1][2] * v[2],
            T[2][0] * v[0] + T[2][1] * v[1] + T[2][2] * v[2])


# --------------------------------------------------------------------------------------------
# URDF
# --------------------------------------------------------------------------------------------


def _floats(s, n=3, default=0.0):
    if s is None:
        return [default] * n
    v = [float(x) for x in s.split()]
    assert len(v) == n, s
    return v


def _origin(el):
    o = el.find("origin") if el is not None else None
    if o is None:
        return [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    return _floats(o.get("xyz")), _floats(o.get("rpy"))


class Urdf:
    """Minimal URDF model: joints (tree), per-link collision elements."""

    def __init__(self, path):
        self.path = path
        root = ET.parse(path).getroot()
        self.links = [l.get("name") for l in root.findall("link")]
        self.joints = []
        for j in root.findall("joint"):
            xyz, rpy = _origin(j)
            ax = j.find("axis")
            lim = j.find("limit")
            self.joints.append({
                "name": j.get("name"), "type": j.get("type"),
                "parent": j.find("parent").get("link"), "child": j.find("child").get("link"),
                "xyz": xyz, "rpy": rpy, "T": origin_matrix(xyz, rpy),
                "axis": _floats(ax.get("xyz")) if ax is not None else [1.0, 0.0, 0.0],
                "lower": float(lim.get("lower")) if lim is not None and lim.get("lower") else None,
                "upper": float(lim.get("upper")) if lim is not None and lim.get("upper") else None,
            })
        self.collisions = {}
        for l in root.findall("link"):
            items = []
            for c in l.findall("collision"):
                xyz, rpy = _origin(c)
                g = c.find("geometry")[0]
                items.append({"name": c.get("name"), "T": origin_matrix(xyz, rpy), "type": g.tag,
                              "attrib": dict(g.attrib)})
            self.collisions[l.get("name")] = items
        # topological order from the root
        children = {}
        for j in self.joints:
            children.setdefault(j["parent"], []).append(j)
        child_links = {j["child"] for j in self.joints}
        roots = [l for l in self.links if l not in child_links]
        assert len(roots) == 1, roots
        self.root = roots[0]
        self.order = []
        stack = [self.root]
        while stack:
            l = stack.pop(0)
            for j in children.get(l, []):
                self.order.append(j)
                stack.append(j["child"])
        self.active = [j["name"] for j in self.order if j["type"] in ("revolute", "continuous", "prismatic")]

    def fk(self, q):
        """q: dict joint name -> value. Returns dict link -> 4x4 pose in the root frame."""
        X = {self.root: identity()}
        for j in self.order:
            T = matmul(X[j["parent"]], j["T"])
            if j["type"] in ("revolute", "continuous"):
                T = matmul(T, transform(axis_angle(j["axis"], q[j["name"]]), (0.0, 0.0, 0.0)))
            elif j["type"] == "prismatic":
                a = j["axis"]
                d = q[j["name"]]
                T = matmul(T, transform(axis_angle((0, 0, 1), 0.0), (a[0] * d, a[1] * d, a[2] * d)))
            X[j["child"]] = T
        return X


# --------------------------------------------------------------------------------------------
# OBJ
# --------------------------------------------------------------------------------------------


def read_obj(path):
    V, F = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                V.append(tuple(float(x) for x in line.split()[1:4]))
            elif line.startswith("f "):
                idx = [int(tok.split("/")[0]) for tok in line.split()[1:]]
                idx = [i - 1 if i > 0 else len(V) + i for i in idx]
                for k in range(1, len(idx) - 1):  # fan triangulation
                    F.append((idx[0], idx[k], idx[k + 1]))
    return V, F


def mesh_volume(V, F):
    """Signed-tetrahedron volume (exact for a closed, consistently oriented mesh)."""
    s = 0.0
    for a, b, c in F:
        p, q, r = V[a], V[b], V[c]
        s += (p[0] * (q[1] * r[2] - q[2] * r[1]) - p[1] * (q[0] * r[2] - q[2] * r[0]) +
              p[2] * (q[0] * r[1] - q[1] * r[0]))
    return abs(s) / 6.0


def surface_samples(V, F, spacing):
    """Points on every triangle on a barycentric grid with about `spacing` between points."""
    out = []
    for a, b, c in F:
        p, q, r = V[a], V[b], V[c]
        L = max(math.dist(p, q), math.dist(q, r), math.dist(r, p))
        n = max(1, int(math.ceil(L / spacing)))
        for i in range(n + 1):
            for k in range(n + 1 - i):
                u, v = i / n, k / n
                w = 1.0 - u - v
                out.append(tuple(w * p[m] + u * q[m] + v * r[m] for m in range(3)))
    return out


# --------------------------------------------------------------------------------------------
# geometry
# --------------------------------------------------------------------------------------------


def seg_point_dist(a, b, p):
    ab = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    ap = (p[0] - a[0], p[1] - a[1], p[2] - a[2])
    L2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]
    t = 0.0 if L2 == 0.0 else max(0.0, min(1.0, (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / L2))
    d = (ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2])
    return math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])


def seg_seg_dist(p1, q1, p2, q2):
    """Distance between segments [p1,q1] and [p2,q2] (Ericson, Real-Time Collision Detection 5.1.9)."""
    d1 = (q1[0] - p1[0], q1[1] - p1[1], q1[2] - p1[2])
    d2 = (q2[0] - p2[0], q2[1] - p2[1], q2[2] - p2[2])
    r = (p1[0] - p2[0], p1[1] - p2[1], p1[2] - p2[2])
    a = d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]
    e = d2[0] * d2[0] + d2[1] * d2[1] + d2[2] * d2[2]
    f = d2[0] * r[0] + d2[1] * r[1] + d2[2] * r[2]
    eps = 1e-15
    if a <= eps and e <= eps:
        s = t = 0.0
    elif a <= eps:
        s = 0.0
        t = min(1.0, max(0.0, f / e))
    else:
        c = d1[0] * r[0] + d1[1] * r[1] + d1[2] * r[2]
        if e <= eps:
            t = 0.0
            s = min(1.0, max(0.0, -c / a))
        else:
            b = d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2]
            den = a * e - b * b
            s = min(1.0, max(0.0, (b * f - c * e) / den)) if den > eps else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = min(1.0, max(0.0, -c / a))
            elif t > 1.0:
                t = 1.0
                s = min(1.0, max(0.0, (b - c) / a))
    c1 = (p1[0] + d1[0] * s, p1[1] + d1[1] * s, p1[2] + d1[2] * s)
    c2 = (p2[0] + d2[0] * t, p2[1] + d2[1] * t, p2[2] + d2[2] * t)
    return math.dist(c1, c2)
