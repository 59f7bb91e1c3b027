#!/usr/bin/env python3
"""Derive the self-collision pairs to disable and write configs/robots/panda/panda.srdf (pure Python).

Geometry: the collision primitives of OUR panda.urdf as written: capsules (a <link>_capsuleK
cylinder + its two spheres), spheres and flat-ended cylinders. Distances: exact segment-segment for
capsule pairs; for pairs involving a cylinder a rigorous LOWER bound (alternating projections to find
a near-closest pair, then the separating-axis gap along that direction, never above the true
distance), so the "Never" decisions are conservative.
Kinematics: our URDF's FK. Joint values: uniform within our URDF limits, plus LIMIT_BIAS of the
samples with every joint at a limit with probability 1/3.

Pairs among the 11 links with geometry (panda_link0..7, panda_hand, panda_leftfinger/rightfinger):
  * Adjacent: connected by one joint (panda_link8 carries no geometry, so panda_link7 - panda_hand
    through the fixed panda_joint8 + panda_hand_joint counts as adjacent);
  * rigidly connected but not adjacent (both fingers and panda_link7 are fixed to panda_hand): the
    distance is a constant; "Never" if it is >= THRESHOLD, else they must be handled by hand;
  * every other pair (separated by at least one full link): minimum distance over N_SAMPLES random
    configurations, then a local descent (random perturbations, shrinking steps, within limits)
    from the REFINE_STARTS closest samples. "Never" only if the refined minimum >= THRESHOLD (1 cm).
    A pair is dropped from the search as soon as one configuration brings it below THRESHOLD.
"""
import math
import multiprocessing as mp
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pandakin as pk  # noqa: E402

N_SAMPLES = int(os.environ.get("PANDA_PAIRS_SAMPLES", "200000"))
LIMIT_BIAS = 0.1
THRESHOLD = 0.01  # [m]
REFINE_STARTS = 20
REFINE_STEPS = 400
SEED = 20240601
URDF = os.path.join(pk.CONFIG_DIR, "panda.urdf")
OUT = os.path.join(pk.CONFIG_DIR, "panda.srdf")
GEOM_LINKS = ["panda_link0", "panda_link1", "panda_link2", "panda_link3", "panda_link4",
              "panda_link5", "panda_link6", "panda_link7", "panda_hand", "panda_leftfinger",
              "panda_rightfinger"]


def primitives(model):
    """link -> list of primitives in the link frame: ("cap", a, b, r) for a capsule (a URDF
    <link>_capsuleK cylinder + its two spheres) or a sphere (a == b), ("cyl", c, u, h, R) for a
    flat-ended cylinder (centre, unit axis, half-length, radius)."""
    out = {}
    for link, cols in model.collisions.items():
        prims = []
        names = {c["name"] for c in cols}
        for c in cols:
            n, T = c["name"], c["T"]
            if n.endswith("_sphere_a") or n.endswith("_sphere_b"):
                continue  # part of a capsule, handled with its cylinder
            if c["type"] == "cylinder":
                h = 0.5 * float(c["attrib"]["length"])
                r = float(c["attrib"]["radius"])
                if n.endswith("_cylinder") and n[:-len("_cylinder")] + "_sphere_a" in names:
                    prims.append(("cap", pk.apply(T, (0, 0, -h)), pk.apply(T, (0, 0, h)), r))
                else:
                    prims.append(("cyl", pk.apply(T, (0, 0, 0)), pk.apply_rot(T, (0, 0, 1)), h, r))
            elif c["type"] == "sphere":
                p = pk.apply(T, (0, 0, 0))
                prims.append(("cap", p, p, float(c["attrib"]["radius"])))
            else:
                raise ValueError(c["type"])
        if prims:
            out[link] = prims
    return out


def to_world(T, p):
    if p[0] == "cap":
        return ("cap", pk.apply(T, p[1]), pk.apply(T, p[2]), p[3])
    return ("cyl", pk.apply(T, p[1]), pk.apply_rot(T, p[2]), p[3], p[4])


def bound_capsule(p):
    """Capsule containing the primitive (itself for a capsule; same axis segment + radius for a
    cylinder), so its distance is a lower bound."""
    if p[0] == "cap":
        return p[1], p[2], p[3]
    c, u, h, R = p[1], p[2], p[3], p[4]
    return (tuple(c[i] - h * u[i] for i in range(3)), tuple(c[i] + h * u[i] for i in range(3)), R)


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def project(p, x):
    """Closest point of the (solid) primitive p to x."""
    if p[0] == "cap":
        a, b, r = p[1], p[2], p[3]
        ab = tuple(b[i] - a[i] for i in range(3))
        L2 = _dot(ab, ab)
        t = 0.0 if L2 == 0 else max(0.0, min(1.0, _dot(tuple(x[i] - a[i] for i in range(3)), ab) / L2))
        s = tuple(a[i] + t * ab[i] for i in range(3))
        v = tuple(x[i] - s[i] for i in range(3))
        n = math.sqrt(_dot(v, v))
        return x if n <= r else tuple(s[i] + r * v[i] / n for i in range(3))
    c, u, h, R = p[1], p[2], p[3], p[4]  # solid cylinder = [-h, h] x disc: clamp both
    v = tuple(x[i] - c[i] for i in range(3))
    t = _dot(v, u)
    w = tuple(v[i] - t * u[i] for i in range(3))
    rho = math.sqrt(_dot(w, w))
    t = max(-h, min(h, t))
    k = 1.0 if rho <= R else R / rho
    return tuple(c[i] + t * u[i] + k * w[i] for i in range(3))


def support(p, n):
    """max over the primitive of n . x (|n| = 1)."""
    if p[0] == "cap":
        return max(_dot(n, p[1]), _dot(n, p[2])) + p[3]
    c, u, h, R = p[1], p[2], p[3], p[4]
    nu = _dot(n, u)
    return _dot(n, c) + h * abs(nu) + R * math.sqrt(max(0.0, 1.0 - nu * nu))


def prim_distance(A, B, lb0=None):
    """Rigorous LOWER bound of the distance between two convex primitives (exact for two capsules;
    0 if they intersect). Otherwise: alternating projections give a near-closest pair (a, b); the
    direction n = (b - a)/|b - a| gives the separating-axis bound min_B n.y - max_A n.x, which is
    never above the true distance; the result is the larger of that and the bounding-capsule bound."""
    a1, b1, r1 = bound_capsule(A)
    a2, b2, r2 = bound_capsule(B)
    lb = pk.seg_seg_dist(a1, b1, a2, b2) - r1 - r2 if lb0 is None else lb0
    if A[0] == "cap" and B[0] == "cap":
        return lb
    x = B[1]
    a = b = None
    for _ in range(60):
        a = project(A, x)
        b = project(B, a)
        if math.dist(b, x) < 1e-9:
            break
        x = b
    d = math.dist(a, b)
    if d < 1e-9:
        return min(lb, 0.0) if lb < 0 else 0.0
    n = tuple((b[i] - a[i]) / d for i in range(3))
    sep = -support(B, tuple(-v for v in n)) - support(A, n)
    return max(lb, sep)


def adjacency(model):
    parent = {j["child"]: j["parent"] for j in model.joints}
    geom = set(GEOM_LINKS)

    def geom_parent(l):
        p = parent.get(l)
        while p is not None and p not in geom:
            p = parent.get(p)
        return p
    adj = set()
    for l in GEOM_LINKS:
        p = geom_parent(l)
        if p:
            adj.add(frozenset((l, p)))
    return adj


def rigid_group(model, link):
    """Topmost link reached from `link` through fixed joints only."""
    parent = {j["child"]: j for j in model.joints}
    while link in parent and parent[link]["type"] == "fixed":
        link = parent[link]["parent"]
    return link


_M = _CAPS = _PAIRS = None


def _init():
    global _M, _CAPS
    _M = pk.Urdf(URDF)
    _CAPS = primitives(_M)


def pair_distance(X, prims, l1, l2, stop_below=-math.inf):
    """Lower bound of the distance between links l1 and l2 at poses X (min over primitive pairs).
    Primitive pairs whose bounding-capsule distance is already >= the running minimum are skipped."""
    w1 = [to_world(X[l1], p) for p in prims[l1]]
    w2 = [to_world(X[l2], p) for p in prims[l2]]
    best = math.inf
    for A in w1:
        ca = bound_capsule(A)
        for B in w2:
            cb = bound_capsule(B)
            lb = pk.seg_seg_dist(ca[0], ca[1], cb[0], cb[1]) - ca[2] - cb[2]
            if lb >= best:
                continue
            d = prim_distance(A, B, lb)
            if d < best:
                best = d
                if best < stop_below:
                    return best
    return best


def sample_q(rng, lims):
    q = {}
    bias = rng.random() < LIMIT_BIAS
    for n, (lo, hi) in lims.items():
        if bias and rng.random() < 1.0 / 3.0:
            q[n] = lo if rng.random() < 0.5 else hi
        else:
            q[n] = rng.uniform(lo, hi)
    return q


def worker(args):
    seed, n, pairs = args
    rng = random.Random(seed)
    lims = {j["name"]: (j["lower"], j["upper"]) for j in _M.joints if j["type"] == "revolute"}
    alive = set(pairs)
    best = {p: [] for p in pairs}  # list of (d, q) of the closest samples
    for _ in range(n):
        if not alive:
            break
        q = sample_q(rng, lims)
        X = _M.fk(q)
        for p in list(alive):
            d = pair_distance(X, _CAPS, *p)
            lst = best[p]
            if len(lst) < REFINE_STARTS or d < lst[-1][0]:
                lst.append((d, q))
                lst.sort(key=lambda t: t[0])
                del lst[REFINE_STARTS:]
            if d < THRESHOLD:
                alive.discard(p)
    return best


def refine(pair, starts, lims, rng):
    best_d, best_q = min(starts, key=lambda t: t[0])
    for d0, q0 in starts:
        d, q = d0, dict(q0)
        step = 0.2
        for _ in range(REFINE_STEPS):
            cand = {n: min(hi, max(lo, q[n] + rng.gauss(0.0, step))) for n, (lo, hi) in lims.items()}
            dc = pair_distance(_M.fk(cand), _CAPS, *pair)
            if dc < d:
                d, q = dc, cand
            else:
                step = max(0.002, step * 0.98)
        if d < best_d:
            best_d, best_q = d, q
    return best_d, best_q


def main():
    _init()
    adj = adjacency(_M)
    pairs_all = [(a, b) for i, a in enumerate(GEOM_LINKS) for b in GEOM_LINKS[i + 1:]]
    adjacent, rigid, sampled = [], [], []
    for p in pairs_all:
        if frozenset(p) in adj:
            adjacent.append(p)
        elif rigid_group(_M, p[0]) == rigid_group(_M, p[1]):
            rigid.append(p)
        else:
            sampled.append(p)
    q0 = {n: 0.0 for n in _M.active}
    X0 = _M.fk(q0)
    rigid_d = {p: pair_distance(X0, _CAPS, *p) for p in rigid}

    nproc = max(1, min(2, os.cpu_count() or 1))
    chunks = [(SEED + k, N_SAMPLES // nproc, sampled) for k in range(nproc)]
    with mp.Pool(nproc, initializer=_init) as pool:
        results = pool.map(worker, chunks)
    merged = {p: sorted(sum((r[p] for r in results), []), key=lambda t: t[0])[:REFINE_STARTS]
              for p in sampled}
    lims = {j["name"]: (j["lower"], j["upper"]) for j in _M.joints if j["type"] == "revolute"}
    rng = random.Random(SEED)
    report = []
    never = []
    for p in sampled:
        dmin = merged[p][0][0]
        if dmin < THRESHOLD:
            report.append((p, dmin, None, "collidable (sample below 1 cm)"))
            continue
        dref, qref = refine(p, merged[p], lims, rng)
        if dref >= THRESHOLD:
            never.append((p, dmin, dref))
            report.append((p, dmin, dref, "Never"))
        else:
            report.append((p, dmin, dref, "collidable (local descent below 1 cm)"))

    print(f"{N_SAMPLES} samples ({LIMIT_BIAS:.0%} limit-biased), threshold {THRESHOLD*100:.0f} cm")
    print("| pair | reason | min distance, samples [mm] | after local descent [mm] |")
    print("|---|---|---|---|")
    for p in adjacent:
        print(f"| {p[0]} - {p[1]} | Adjacent | - | - |")
    for p in rigid:
        print(f"| {p[0]} - {p[1]} | rigid, constant distance | {rigid_d[p]*1000:.1f} | - |")
    for p, dmin, dref, why in report:
        print(f"| {p[0]} - {p[1]} | {why} | {dmin*1000:.1f} | {'-' if dref is None else f'{dref*1000:.1f}'} |")

    lines = ['<?xml version="1.0"?>', "<!--",
             "  recede: semantic description of the Franka Emika Panda (configs/robots/panda/panda.urdf),",
             "  generated by scripts/panda/srdf_pairs.py - edit the script, not this file.",
             "  Groups: panda_arm = chain panda_link0 -> panda_link8; hand = panda_hand + fixed fingers.",
             "  Named states: ready (Franka's usual start pose); home = the almost straight arm [0, 0, 0, -0.1,",
             "  0, 1.571, 0.785]: joint4 must lie in [-3.0718, -0.0698], and joint6 = 0 folds the hand onto",
             "  panda_link5 (self-collision), so joints 6/7 are those of ready. Both are checked collision-free.",
             "  disable_collisions, derived from OUR collision primitives (cylinders, capsules) and OUR FK:",
             "   * Adjacent: links joined by one joint (panda_link8 has no geometry, so panda_link7 -",
             "     panda_hand counts as adjacent);",
             "   * Never, rigid: links fixed to each other (fingers and panda_link7 via panda_hand) whose",
             f"     constant distance is >= {THRESHOLD*100:.0f} cm;",
             "   * Never, sampled: pairs separated by at least one full link whose minimum distance over",
             f"     {N_SAMPLES} random configurations within the current Franka limits ({LIMIT_BIAS:.0%} biased",
             "     to the limits) and after a local descent from the closest samples stayed >= "
             f"{THRESHOLD*100:.0f} cm.",
             "  Distances below are the minimum found [mm] (sampled / after descent; rigorous lower bounds).",
             "-->", '<robot name="panda">',
             '  <group name="panda_arm">', '    <chain base_link="panda_link0" tip_link="panda_link8"/>',
             "  </group>",
             '  <group name="hand">', '    <link name="panda_hand"/>', '    <link name="panda_leftfinger"/>',
             '    <link name="panda_rightfinger"/>', "  </group>",
             '  <group_state name="ready" group="panda_arm">']
    ready = [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
    home = [0, 0, 0, -0.1, 0, 1.571, 0.785]
    for i, v in enumerate(ready):
        lines.append(f'    <joint name="panda_joint{i+1}" value="{v}"/>')
    lines += ["  </group_state>", '  <group_state name="home" group="panda_arm">']
    for i, v in enumerate(home):
        lines.append(f'    <joint name="panda_joint{i+1}" value="{v}"/>')
    lines += ["  </group_state>",
              '  <end_effector name="hand" group="hand" parent_link="panda_link8" parent_group="panda_arm"/>']
    for p in adjacent:
        lines.append(f'  <disable_collisions link1="{p[0]}" link2="{p[1]}" reason="Adjacent"/>')
    for p in rigid:
        if rigid_d[p] >= THRESHOLD:
            lines.append(f'  <disable_collisions link1="{p[0]}" link2="{p[1]}" reason="Never"/>'
                         f'  <!-- rigid, {rigid_d[p]*1000:.1f} mm -->')
    for p, dmin, dref in never:
        lines.append(f'  <disable_collisions link1="{p[0]}" link2="{p[1]}" reason="Never"/>'
                     f'  <!-- {dmin*1000:.1f} / {dref*1000:.1f} mm -->')
    lines += ["</robot>", ""]
    with open(OUT, "w") as fh:
        fh.write("\n".join(lines))
    # named states must be collision-free among the pairs still checked
    for name, vals in (("ready", ready), ("home", home)):
        X = _M.fk({f"panda_joint{i+1}": v for i, v in enumerate(vals)})
        checked = [p for p, *_, why in report if why != "Never"]
        dm, pm = min((pair_distance(X, _CAPS, *p), p) for p in checked)
        print(f"state {name}: min distance over the pairs still checked {dm*1000:.1f} mm ({pm[0]} - {pm[1]})")
    print("wrote", OUT)


if __name__ == "__main__":
    main()
