#!/usr/bin/env python3
"""Fit covering collision primitives (capsules, cylinders, boxes) to the Panda collision meshes.

Pure Python (no numpy). Input: the reference collision meshes of the MotionBenchMaker/VAMP Panda
(data/panda_reference/meshes/collision/*.obj) placed in their link frames with the
reference URDF's <collision><origin> (only panda_rightfinger has one: rpy 0 0 pi).

Method, per link (primitives: capsules = URDF cylinder + two spheres, spheres, and flat-ended
cylinders; the fixed base panda_link0 is one vertical cylinder whose bottom sits on the mounting plane):
  * points = mesh vertices + surface samples on every triangle (barycentric grid ~SAMPLE_SPACING
    apart), so that the union covers the triangles, not only the vertices;
  * capsule fit of a point set along a direction d: the axis passes through the centre of the
    minimal enclosing circle (Welzl) of the points projected on the plane normal to d; the radius is
    swept from that circle's radius upwards and for each radius the shortest segment still covering
    every point is computed exactly; the smallest-volume (radius, segment) wins; MARGIN is then added
    to the radius, so every point is at least MARGIN inside;
  * housings: 2-3 capsules along hand-chosen directions (SPECS: the link's joint axis and the next
    joint's axis), clustered on the vertices (Lloyd-like: assign each vertex to the capsule it is
    deepest in, refit, keep the smallest total volume); each cluster then gets the smaller of a
    capsule and a flat cylinder along that direction (the housings end in flat faces, where a
    capsule's end cap would overshoot by up to its radius);
  * fillets: the coarse meshes have large triangles spanning the two housings whose interior lies
    up to 50 mm outside the housing capsules although all their corners are inside. The samples that
    are not yet MARGIN deep inside get an extra capsule or cylinder (best of EXTRA_DIRS and their
    principal axis),
    up to MAX_EXTRA times, until every sample is covered.
Output: scripts/panda/fitted_primitives.json (link frame; capsule = segment a-b + radius) and a table:
max uncovered distance (max over points of the signed distance to the nearest primitive surface,
negative = inside) for vertices and for surface samples, union volume of the primitives (2.5 mm grid),
mesh volume, and the ratios to the mesh bounding box and to the mesh volume. The same grid gives the
uniform-density centre of mass and inertia (per unit mass) used by make_urdf.py.
"""
import json
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pandakin as pk  # noqa: E402

MARGIN = 0.003          # [m] every mesh point at least this far inside its primitive
SAMPLE_SPACING = 0.004  # [m] surface sample spacing
GRID = 0.0025           # [m] grid for union volume / inertia
MAX_EXTRA = 3           # extra (fillet) capsules per link
_S2 = 1.0 / math.sqrt(2.0)
EXTRA_DIRS = [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (_S2, _S2, 0.0), (_S2, -_S2, 0.0),
              (_S2, 0.0, _S2), (_S2, 0.0, -_S2), (0.0, _S2, _S2), (0.0, _S2, -_S2)]
OUT_JSON = os.path.join(pk.HERE, "fitted_primitives.json")

LINKS = ["panda_link0", "panda_link1", "panda_link2", "panda_link3", "panda_link4", "panda_link5",
         "panda_link6", "panda_link7", "panda_hand", "panda_leftfinger", "panda_rightfinger"]


# ----------------------------------------------------------------------------------------------
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def normalize(v):
    n = math.sqrt(dot(v, v))
    return (v[0] / n, v[1] / n, v[2] / n)


def basis(d):
    a = (1.0, 0.0, 0.0) if abs(d[0]) < 0.9 else (0.0, 1.0, 0.0)
    u = normalize(cross(d, a))
    w = cross(d, u)
    return u, w


def principal_axis(P):
    n = len(P)
    m = [sum(p[i] for p in P) / n for i in range(3)]
    C = [[sum((p[i] - m[i]) * (p[j] - m[j]) for p in P) / n for j in range(3)] for i in range(3)]
    v = (0.577, 0.577, 0.577)
    for _ in range(200):  # power iteration
        v = normalize(tuple(C[i][0] * v[0] + C[i][1] * v[1] + C[i][2] * v[2] for i in range(3)))
    return v


def min_enclosing_circle(pts):
    P = list(pts)
    random.Random(1).shuffle(P)

    def circ2(a, b):
        c = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
        return c, math.dist(a, b) / 2

    def circ3(a, b, c):
        ax, ay = a
        bx, by = b
        cx, cy = c
        d = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
        if abs(d) < 1e-18:  # collinear: widest pair
            cands = [circ2(a, b), circ2(a, c), circ2(b, c)]
            return max(cands, key=lambda t: t[1])
        ux = ((ax * ax + ay * ay) * (by - cy) + (bx * bx + by * by) * (cy - ay) + (cx * cx + cy * cy) * (ay - by)) / d
        uy = ((ax * ax + ay * ay) * (cx - bx) + (bx * bx + by * by) * (ax - cx) + (cx * cx + cy * cy) * (bx - ax)) / d
        return (ux, uy), math.dist((ux, uy), a)

    eps = 1e-12
    c, r = P[0], 0.0
    for i in range(1, len(P)):
        if math.dist(P[i], c) > r + eps:
            c, r = P[i], 0.0
            for j in range(i):
                if math.dist(P[j], c) > r + eps:
                    c, r = circ2(P[i], P[j])
                    for k in range(j):
                        if math.dist(P[k], c) > r + eps:
                            c, r = circ3(P[i], P[j], P[k])
    r = max(math.dist(p, c) for p in P)  # exact cover
    return c, r


def fit_axis(P, d):
    """Best capsule and cylinder along direction d covering P (before margin)."""
    u, w = basis(d)
    proj = [(dot(p, u), dot(p, w)) for p in P]
    t = [dot(p, d) for p in P]
    c2, r0 = min_enclosing_circle(proj)
    rho2 = [(x - c2[0]) ** 2 + (y - c2[1]) ** 2 for x, y in proj]
    axis_pt = (c2[0] * u[0] + c2[1] * w[0], c2[0] * u[1] + c2[1] * w[1], c2[0] * u[2] + c2[1] * w[2])

    def seg_for(r):
        rr = r * r
        hs = [math.sqrt(max(0.0, rr - q)) for q in rho2]
        t1 = max(ti - h for ti, h in zip(t, hs))
        t0 = min(ti + h for ti, h in zip(t, hs))
        if t1 < t0:
            t0 = t1 = 0.5 * (t0 + t1)
        return t0, t1

    def cap_vol(r, t0, t1):
        R = r + MARGIN
        return math.pi * R * R * (t1 - t0) + 4.0 / 3.0 * math.pi * R ** 3

    best = None
    span = max(t) - min(t)
    for k in range(0, 41):
        r = r0 + 1e-9 + k * (0.5 * span + r0) / 40.0 * 0.5
        t0, t1 = seg_for(r)
        v = cap_vol(r, t0, t1)
        if best is None or v < best[0]:
            best = (v, r, t0, t1)
    # local refinement around the best radius
    step = (0.5 * span + r0) / 80.0
    v, r, t0, t1 = best
    while step > 1e-5:
        improved = False
        for rr in (r - step, r + step):
            if rr <= r0:
                continue
            a0, a1 = seg_for(rr)
            vv = cap_vol(rr, a0, a1)
            if vv < v:
                v, r, t0, t1 = vv, rr, a0, a1
                improved = True
        if not improved:
            step *= 0.5
    R = r + MARGIN
    pa = tuple(axis_pt[i] + t0 * d[i] for i in range(3))
    pb = tuple(axis_pt[i] + t1 * d[i] for i in range(3))
    capsule = {"type": "capsule", "a": pa, "b": pb, "radius": R, "volume": v}
    Rc = r0 + 1e-9 + MARGIN
    tmin, tmax = min(t) - MARGIN, max(t) + MARGIN
    centre = tuple(axis_pt[i] + 0.5 * (tmin + tmax) * d[i] for i in range(3))
    cylinder = {"type": "cylinder", "center": centre, "axis": d, "radius": Rc,
                "length": tmax - tmin, "volume": math.pi * Rc * Rc * (tmax - tmin)}
    return capsule, cylinder


def fit_capsule_dir(P, d):
    return fit_axis(P, d)[0]


def line_dist(p, c, d):
    v = (p[0] - c[0], p[1] - c[1], p[2] - c[2])
    t = dot(v, d)
    return math.sqrt(max(0.0, dot(v, v) - t * t))


def cluster_fit(P, spec, iters=12):
    """Lloyd-style fit of len(spec) capsules with fixed directions to the points P.

    spec: list of (direction, point on the initial axis line). Points are first assigned to the
    nearest initial axis line; then repeatedly to the capsule they are deepest inside (smallest
    signed distance), and each capsule is refitted (fixed direction, exact cover of its points).
    The iterate with the smallest total volume is returned as (volume, capsules, assignment)."""
    dirs = [normalize(d) for d, _ in spec]
    assign = [min(range(len(spec)), key=lambda k: line_dist(p, spec[k][1], dirs[k])) for p in P]
    best = None
    for _ in range(iters):
        caps = []
        for k in range(len(spec)):
            Q = [p for p, a in zip(P, assign) if a == k]
            caps.append(fit_capsule_dir(Q, dirs[k]) if len(Q) >= 2 else None)
        if any(c is None for c in caps):
            break
        vol = sum(c["volume"] for c in caps)
        if best is None or vol < best[0] - 1e-12:
            best = (vol, caps, list(assign))
        new = [min(range(len(caps)), key=lambda k: signed_dist(caps[k], p)) for p in P]
        if new == assign:
            break
        assign = new
    return best


# ----------------------------------------------------------------------------------------------
def signed_dist(prim, p):
    t = prim["type"]
    if t == "capsule":
        return pk.seg_point_dist(prim["a"], prim["b"], p) - prim["radius"]
    if t == "sphere":
        return math.dist(prim["center"], p) - prim["radius"]
    if t == "cylinder":
        c, d = prim["center"], prim["axis"]
        v = (p[0] - c[0], p[1] - c[1], p[2] - c[2])
        ta = dot(v, d)
        rad = math.sqrt(max(0.0, dot(v, v) - ta * ta))
        dr, da = rad - prim["radius"], abs(ta) - 0.5 * prim["length"]
        if dr <= 0 and da <= 0:
            return max(dr, da)
        return math.hypot(max(dr, 0.0), max(da, 0.0))
    if t == "box":
        q = [abs(p[i] - prim["center"][i]) - 0.5 * prim["size"][i] for i in range(3)]
        out = math.sqrt(sum(max(x, 0.0) ** 2 for x in q))
        return out if out > 0 else max(q)
    raise ValueError(t)


def prim_bbox(prim):
    t = prim["type"]
    if t == "capsule":
        r = prim["radius"]
        return ([min(prim["a"][i], prim["b"][i]) - r for i in range(3)],
                [max(prim["a"][i], prim["b"][i]) + r for i in range(3)])
    if t == "cylinder":
        r, h, c, d = prim["radius"], 0.5 * prim["length"], prim["center"], prim["axis"]
        e = [h * abs(d[i]) + r * math.sqrt(max(0.0, 1 - d[i] * d[i])) for i in range(3)]
        return [c[i] - e[i] for i in range(3)], [c[i] + e[i] for i in range(3)]
    if t == "box":
        c, s = prim["center"], prim["size"]
        return [c[i] - s[i] / 2 for i in range(3)], [c[i] + s[i] / 2 for i in range(3)]
    r, c = prim["radius"], prim["center"]
    return [c[i] - r for i in range(3)], [c[i] + r for i in range(3)]


def grid_mass_properties(prims, h=GRID):
    """Volume, centroid and inertia about the centroid (per unit mass) of the union of prims."""
    lo = [min(prim_bbox(p)[0][i] for p in prims) for i in range(3)]
    hi = [max(prim_bbox(p)[1][i] for p in prims) for i in range(3)]
    n = [int(math.ceil((hi[i] - lo[i]) / h)) for i in range(3)]
    bbs = [prim_bbox(p) for p in prims]
    cnt = 0
    S = [0.0] * 3
    S2 = [[0.0] * 3 for _ in range(3)]
    for i in range(n[0]):
        x = lo[0] + (i + 0.5) * h
        px = [k for k, b in enumerate(bbs) if b[0][0] <= x <= b[1][0]]
        for j in range(n[1]):
            y = lo[1] + (j + 0.5) * h
            pxy = [k for k in px if bbs[k][0][1] <= y <= bbs[k][1][1]]
            if not pxy:
                continue
            for k in range(n[2]):
                z = lo[2] + (k + 0.5) * h
                p = (x, y, z)
                for m in pxy:
                    if signed_dist(prims[m], p) <= 0.0:
                        cnt += 1
                        S[0] += x; S[1] += y; S[2] += z
                        S2[0][0] += x * x; S2[1][1] += y * y; S2[2][2] += z * z
                        S2[0][1] += x * y; S2[0][2] += x * z; S2[1][2] += y * z
                        break
    vol = cnt * h ** 3
    c = [S[i] / cnt for i in range(3)]
    cov = [[0.0] * 3 for _ in range(3)]
    for a in range(3):
        for b in range(a, 3):
            cov[a][b] = cov[b][a] = S2[min(a, b)][max(a, b)] / cnt - c[a] * c[b]
    cell = h * h / 12.0  # each cell's own second moment
    for a in range(3):
        cov[a][a] += cell
    tr = cov[0][0] + cov[1][1] + cov[2][2]
    inertia = [[(tr if a == b else 0.0) - cov[a][b] for b in range(3)] for a in range(3)]
    return vol, c, inertia


# ----------------------------------------------------------------------------------------------
def link_points(ref, link):
    col = ref.collisions[link][0]
    fname = col["attrib"]["filename"].replace("package://", pk.REFERENCE_DIR + "/")
    V, F = pk.read_obj(fname)
    T = col["T"]
    V = [pk.apply(T, v) for v in V]
    S = pk.surface_samples(V, F, SAMPLE_SPACING)
    uniq = sorted({(round(v[0], 7), round(v[1], 7), round(v[2], 7)) for v in V})
    return os.path.basename(fname), V, F, uniq, S


X, Y, Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
# Hand-chosen capsule directions (and a point on each initial axis line), per link frame: the joint
# housings of the Panda lie along the link's own joint axis (z) and along the next joint's axis
# (+-y in the link frame for links 1-6); link7's flange carries a bulge along the x=y diagonal
# (its slabs' second cylinder starts on it).
# A link gets an extra capsule only where it reduces the summed volume by >= 10 % (alternatives
# with fewer/more capsules: see README).
# Links 5 and 7: "slabs" — the points are split at the given z values and each slab is clustered on
# its own (every point, vertices and surface samples; no fillet step), because the housing/fillet
# fit above overshoots these two links' meshes by > 20 mm where they meet (far more self-collision
# than the meshes have). Link 5's forearm tube leans towards +y (its cross-sections' y-centre moves
# from 0.005 m at z = -0.26 to 0.065 m at z = 0) and is a stadium, not a circle (x +-0.053, y extent
# up to 0.138): two parallel cylinders along the lean below z = -0.015, the joint-6 housing (y)
# above it. Link 7's flange is a chamfered disc (radius 0.05 at z = 0.052 and 0.107, up to 0.09
# along x = y at z = 0.08): three z-slabs of two flat cylinders each (the centre, the x = y bulge);
# one horizontal cylinder along the diagonal would stick 20 mm out below and above the flange.
LEAN5 = normalize((0.0, 0.225, 0.974))
SPECS = {
    "panda_link0": "cylinder_z_flat_bottom",  # fixed base: flat bottom on the mounting plane
    "panda_link1": [(Z, (0, 0, -0.1)), (Y, (0, 0, 0))],
    # Links 2-4: one slab (all points clustered, no fillet), a third direction for the part
    # between the housings (a fillet cylinder there needs r 72 / 87 / 88 mm): link 2's upper-arm
    # tube is a stadium in x-z (x +-0.055, z -0.055..0.075), two y-cylinders; links 3 and 4 a
    # bridge between their two housings. This keeps the self-collision pairs link 2 / link 4 and
    # link 3 / link 5, which the reference SRDF disables, rare.
    "panda_link2": {"slabs": (-0.06, 0.14),
                    "specs": [[(Y, (0, 0, -0.005)), (Y, (0, 0, 0.045)), (Z, (0, 0, 0.1))]]},
    "panda_link3": {"slabs": (-0.13, 0.06),
                    "specs": [[(Z, (0, 0, -0.05)), (Y, (0.0825, 0, 0)), (Z, (0.05, 0.03, -0.03))]]},
    "panda_link4": {"slabs": (-0.06, 0.12),
                    "specs": [[(Z, (0, 0, 0.05)), (Y, (-0.0825, 0, 0)), (Y, (-0.03, 0, 0.03))]]},
    "panda_link5": {"slabs": (-0.27, -0.015, 0.06),
                    "specs": [[(LEAN5, (0, 0.015, -0.13)), (LEAN5, (0, 0.055, -0.13))],
                              [(Y, (0, 0, 0))]]},
    "panda_link6": [(Z, (0, 0, 0)), (Y, (0.088, 0, 0))],
    "panda_link7": {"slabs": (0.05, 0.064, 0.098, 0.11),
                    "specs": [[(Z, (0, 0, 0)), (Z, (0.04, 0.04, 0))]] * 3},
    "panda_hand": [(Y, (0, 0, 0.05)), (Y, (0, 0, 0.0))],
    "panda_leftfinger": [(Z, (0, 0.009, 0.02)), (Z, (0, 0.026, 0.01))],
    "panda_rightfinger": [(Z, (0, -0.009, 0.02)), (Z, (0, -0.026, 0.01))],
}


def fit_link0(P):
    """Vertical cylinder: enclosing circle of the footprint, top + MARGIN, bottom ON the lowest
    vertex (the mounting plane z = 0), so the base does not reach below the surface it stands on."""
    cap, cyl = fit_axis(P, Z)
    zmin = min(p[2] for p in P)
    zmax = max(p[2] for p in P) + MARGIN
    c = cyl["center"]
    R = cyl["radius"]
    return {"type": "cylinder", "center": (c[0], c[1], 0.5 * (zmin + zmax)), "axis": Z, "radius": R,
            "length": zmax - zmin, "volume": math.pi * R * R * (zmax - zmin)}


def fit_slabs(P, spec):
    """The "slabs" fit: P split at spec["slabs"] (ascending z; the first below and the last above
    every point); per slab, cluster_fit with that slab's (direction, point) list on the slab's
    points, each cluster then the smaller of a capsule and a flat cylinder along its direction.
    Every point lies in one slab and every cluster's primitive covers its points with MARGIN, so
    the union covers P by construction."""
    cuts = spec["slabs"]
    assert all(cuts[0] <= p[2] <= cuts[-1] for p in P), "slab bounds must enclose the link"
    prims = []
    for i, dirs in enumerate(spec["specs"]):
        last = i == len(spec["specs"]) - 1
        Q = [p for p in P if cuts[i] <= p[2] < cuts[i + 1] or (last and p[2] == cuts[-1])]
        if len(dirs) == 1:
            prims.append(min(fit_axis(Q, normalize(dirs[0][0])), key=lambda c: c["volume"]))
            continue
        _, _, assign = cluster_fit(Q, dirs)
        for k, (d, _) in enumerate(dirs):
            C = [p for p, a in zip(Q, assign) if a == k]
            prims.append(min(fit_axis(C, normalize(d)), key=lambda c: c["volume"]))
    return prims


def main():
    ref = pk.Urdf(os.path.join(pk.REFERENCE_DIR, "panda.urdf"))
    results = {}
    rows = []
    for link in LINKS:
        mesh, V, F, Vu, S = link_points(ref, link)
        allpts = Vu + S
        spec = SPECS[link]
        if spec == "cylinder_z_flat_bottom":
            prims = [fit_link0(allpts)]
        elif isinstance(spec, dict):
            prims = fit_slabs(allpts, spec)
        else:
            # 1) capsules along the hand-chosen directions, clustered on the vertices (tight joint
            #    housings); 2) the mesh surface between housings (large fillet triangles whose
            #    interior lies outside both housing capsules) is covered greedily: capsules fitted to
            #    the samples that are not yet MARGIN deep inside, best of EXTRA_DIRS (+ their
            #    principal axis), up to MAX_EXTRA times.
            _, caps, assign = cluster_fit(Vu, spec)
            prims = []
            for k, c in enumerate(caps):  # flat-ended housings: a cylinder if it is smaller
                Q = [p for p, a in zip(Vu, assign) if a == k]
                prims.append(min(fit_axis(Q, normalize(spec[k][0])), key=lambda c: c["volume"]))
            for _ in range(MAX_EXTRA):
                unc = [p for p in S if min(signed_dist(c, p) for c in prims) > -MARGIN + 1e-9]
                if not unc:
                    break
                dirs = list(EXTRA_DIRS) + ([principal_axis(unc)] if len(unc) > 4 else [])
                cands = [c for d in dirs for c in fit_axis(unc, d)]
                prims.append(min(cands, key=lambda c: c["volume"]))
        for p in prims:
            if p["type"] == "capsule" and math.dist(p["a"], p["b"]) < 1e-4:
                c = tuple(0.5 * (p["a"][i] + p["b"][i]) for i in range(3))
                p.update({"type": "sphere", "center": c, "radius": p["radius"] + 0.5 * math.dist(p["a"], p["b"])})
                del p["a"], p["b"]
        worst_v = max(min(signed_dist(pr, p) for pr in prims) for p in V)
        worst_s = max(min(signed_dist(pr, p) for pr in prims) for p in S)
        vol, com, inertia = grid_mass_properties(prims)
        mvol = pk.mesh_volume(V, F)
        lo = [min(v[i] for v in V) for i in range(3)]
        hi = [max(v[i] for v in V) for i in range(3)]
        bbox = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
        for p in prims:
            p.pop("volume", None)
        results[link] = {"mesh": mesh, "vertices": len(V), "triangles": len(F),
                         "surface_samples": len(S), "primitives": prims,
                         "max_uncovered_vertex_m": worst_v, "max_uncovered_sample_m": worst_s,
                         "union_volume_m3": vol, "mesh_volume_m3": mvol, "mesh_bbox_volume_m3": bbox,
                         "unit_mass_com": com, "unit_mass_inertia_about_com": inertia}
        desc = " + ".join(p["type"] for p in prims)
        rows.append((link, desc, worst_v, worst_s, vol, mvol, bbox))
    meta = {"margin_m": MARGIN, "sample_spacing_m": SAMPLE_SPACING, "grid_m": GRID,
            "source_meshes": "panda_reference/meshes/collision (MotionBenchMaker/VAMP Panda)"}
    with open(OUT_JSON, "w") as f:
        json.dump({"meta": meta, "links": results}, f, indent=1, sort_keys=True)
    print(f"margin {MARGIN*1000:.1f} mm, surface sample spacing {SAMPLE_SPACING*1000:.1f} mm, grid {GRID*1000:.1f} mm")
    print("| link | primitives | max uncovered, vertices [mm] | max uncovered, surface samples [mm] |"
          " union vol [cm^3] | mesh vol [cm^3] | mesh bbox [cm^3] | union/bbox | union/mesh |")
    print("|---|---|---|---|---|---|---|---|---|")
    for link, desc, wv, ws, vol, mvol, bbox in rows:
        print(f"| {link} | {desc} | {wv*1000:.2f} | {ws*1000:.2f} | {vol*1e6:.0f} | {mvol*1e6:.0f} |"
              f" {bbox*1e6:.0f} | {vol/bbox:.2f} | {vol/mvol:.2f} |")
    ok = all(r[2] <= 0 and r[3] <= 0 for r in rows)
    print("ALL COVERED (every vertex and surface sample inside a primitive)" if ok else "NOT COVERED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
