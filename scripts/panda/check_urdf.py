#!/usr/bin/env python3
"""Check configs/robots/panda/panda.urdf against the reference (pure Python).

1. FK: every link frame of our URDF vs the MotionBenchMaker/VAMP reference URDF at N random
   configurations (uniform within our joint limits, and N more uniform in [-pi, pi]): max position
   error [m] and max rotation-matrix element error.
2. Coverage, read back from the URDF <collision> elements as written: for every reference mesh
   vertex and surface sample, signed distance to the nearest primitive (cylinder/sphere) of that link.
3. Inertias: positive definite and triangle inequalities; limits.yaml agrees with the URDF limits.
Exit code 0 only if FK error <= 1e-9 m and everything is covered.
"""
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pandakin as pk  # noqa: E402
import fit_primitives as fp  # noqa: E402
import xml.etree.ElementTree as ET  # noqa: E402


def fk_compare(ours, ref, n, seed, within_limits):
    rng = random.Random(seed)
    links = [l for l in ref.links]
    assert set(links) == set(ours.links), (set(links) ^ set(ours.links))
    assert ours.active == ref.active, (ours.active, ref.active)
    jl = {j["name"]: (j["lower"], j["upper"]) for j in ours.joints}
    ep = er = 0.0
    worst = None
    for _ in range(n):
        q = {}
        for name in ours.active:
            lo, hi = jl[name] if within_limits else (-math.pi, math.pi)
            q[name] = rng.uniform(lo, hi)
        A, B = ours.fk(q), ref.fk(q)
        for l in links:
            e = max(abs(A[l][i][3] - B[l][i][3]) for i in range(3))
            r = max(abs(A[l][i][k] - B[l][i][k]) for i in range(3) for k in range(3))
            if e > ep:
                ep, worst = e, l
            er = max(er, r)
    return ep, er, worst


def urdf_prims(ours):
    out = {}
    for link, cols in ours.collisions.items():
        prims = []
        for c in cols:
            T = c["T"]
            if c["type"] == "sphere":
                prims.append({"type": "sphere", "center": pk.apply(T, (0, 0, 0)),
                              "radius": float(c["attrib"]["radius"])})
            elif c["type"] == "cylinder":
                prims.append({"type": "cylinder", "center": pk.apply(T, (0, 0, 0)),
                              "axis": pk.apply_rot(T, (0, 0, 1)), "radius": float(c["attrib"]["radius"]),
                              "length": float(c["attrib"]["length"])})
            else:
                raise ValueError(c["type"])
        out[link] = prims
    return out


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
    ours = pk.Urdf(os.path.join(pk.CONFIG_DIR, "panda.urdf"))
    ref = pk.Urdf(os.path.join(pk.REFERENCE_DIR, "panda.urdf"))
    ok = True
    for within, seed in ((True, 1), (False, 2)):
        ep, er, worst = fk_compare(ours, ref, n, seed, within)
        tag = "within joint limits" if within else "q uniform in [-pi, pi]"
        print(f"FK vs reference, {n} configurations {tag}, {len(ref.links)} link frames each: "
              f"max position error {ep:.3e} m (at {worst}), max rotation element error {er:.3e}")
        ok &= ep <= 1e-9
    prims = urdf_prims(ours)
    print("coverage from the URDF as written (signed distance to nearest primitive; <= 0 is inside):")
    for link in fp.LINKS:
        _, V, F, _, S = fp.link_points(ref, link)
        wv = max(min(fp.signed_dist(p, v) for p in prims[link]) for v in V)
        ws = max(min(fp.signed_dist(p, s) for p in prims[link]) for s in S)
        print(f"  {link:18s} {len(prims[link]):2d} collision elements  vertices {wv*1000:+.3f} mm"
              f"  surface samples {ws*1000:+.3f} mm")
        ok &= wv <= 0 and ws <= 0
    root = ET.parse(os.path.join(pk.CONFIG_DIR, "panda.urdf")).getroot()
    for l in root.findall("link"):
        i = l.find("inertial")
        if i is None:
            continue
        a = i.find("inertia").attrib
        I = [[float(a["ixx"]), float(a["ixy"]), float(a["ixz"])], [float(a["ixy"]), float(a["iyy"]), float(a["iyz"])],
             [float(a["ixz"]), float(a["iyz"]), float(a["izz"])]]
        sys.path.insert(0, pk.HERE)
        from make_urdf import check_inertia
        good = check_inertia(I)
        ok &= good
        print(f"  inertia {l.get('name'):18s} mass {float(i.find('mass').get('value')):.4f} kg "
              f"{'valid' if good else 'INVALID'}")
    # limits.yaml vs URDF (simple line parser, no yaml module needed)
    lim = {}
    for line in open(os.path.join(pk.CONFIG_DIR, "limits.yaml")):
        s = line.strip()
        if s.startswith("panda_joint"):
            name, rest = s.split(":", 1)
            kv = dict(x.split(":") for x in rest.strip().strip("{}").split(","))
            lim[name] = {k.strip(): float(v) for k, v in kv.items()}
    for j in root.findall("joint"):
        if j.get("type") != "revolute":
            continue
        L = j.find("limit").attrib
        y = lim[j.get("name")]
        same = (float(L["lower"]) == y["lower"] and float(L["upper"]) == y["upper"] and
                float(L["velocity"]) == y["velocity"] and float(L["effort"]) == y["torque"])
        ok &= same
        if not same:
            print("  limits.yaml disagrees with URDF for", j.get("name"))
    print("limits.yaml consistent with URDF" if ok else "CHECK FAILED")
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
