#!/usr/bin/env python3
"""kinodyn against Pinocchio on every joint type and on floating bases.

    pinocchio_joints.py DIR [--tol 1e-9] [--kinodyn BIN]

Reads the files `cargo run -p kinodyn --example joint_crosscheck -- DIR`
writes: random trees mixing every joint type ("kind": "mixed"), which this
script builds as Pinocchio models joint by joint (JointModelRevoluteUnaligned,
PrismaticUnaligned, HelicalUnaligned, Universal, Spherical, Planar,
FreeFlyer, Translation, and JointModelMimic over the followed joint's
indices), and URDF robots with a floating base ("kind": "urdf"), loaded
with pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()). At every
state it converts kinodyn's configuration to Pinocchio's (quaternions
w, x, y, z -> x, y, z, w; a continuous joint's angle -> cos, sin) and
compares the tool placement, the frame Jacobian in LOCAL_WORLD_ALIGNED,
the mass matrix (crba), rnea and forward dynamics (aba). For models with
mimic joints, which Pinocchio's aba does not take and on which its crba
disagrees with its own rnea when multi-DoF joints lie between a mimic joint
and the joint it follows, M is taken column by column from rnea and forward
dynamics is M^-1 (tau - nle). Pinocchio 4.1 crashes on a mimic of a helical
joint, so the generated models have none (kinodyn's own tests cover them).

With --kinodyn, the command line itself is checked on each URDF robot:
`kinodyn fk`, `jacobian` and `dynamics --floating-base --json` at the first
state against Pinocchio.

Tolerance per quantity (normwise): max |kinodyn - pinocchio| <= tol *
max(1, max |pinocchio|). A URDF's joint damping and friction, which
Pinocchio's rnea and aba leave out, are added to its rnea and taken from
the forces before its aba, as kinodyn's equation of motion has them.
Prints the largest error per quantity and model kind; exit status 0 when
all agree, 1 otherwise, 2 for unreadable input.
"""

import argparse
import glob
import json
import math
import os
import subprocess
import sys

import numpy as np
import pinocchio as pin


def se3(m):
    m = np.asarray(m)
    return pin.SE3(m[:3, :3], m[:3, 3])


def joint_model(j):
    t = j["type"]
    axis = np.asarray(j.get("axis", [0, 0, 1.0]))
    if t == "revolute":
        return pin.JointModelRevoluteUnaligned(axis)
    if t == "prismatic":
        return pin.JointModelPrismaticUnaligned(axis)
    if t == "helical":
        return pin.JointModelHelicalUnaligned(axis, j["pitch"])
    if t == "universal":
        return pin.JointModelUniversal(axis, np.asarray(j["axis2"]))
    if t == "spherical":
        return pin.JointModelSpherical()
    if t == "planar":
        return pin.JointModelPlanar()
    if t == "free_flyer":
        return pin.JointModelFreeFlyer()
    if t == "translation":
        return pin.JointModelTranslation()
    raise ValueError(f"unknown joint type {t}")


def dfs_order(joints):
    """The joints in depth-first order, children in index order: Pinocchio's
    crba takes every subtree's velocities to be contiguous (kinodyn accepts
    any order with parents first)."""
    children = {i: [] for i in range(-1, len(joints))}
    for i, j in enumerate(joints):
        children[j["parent"]].append(i)
    order, stack = [], list(reversed(children[-1]))
    while stack:
        i = stack.pop()
        order.append(i)
        stack.extend(reversed(children[i]))
    return order


def build_mixed(doc):
    model = pin.Model()
    model.gravity = pin.Motion(np.asarray(doc["gravity"]), np.zeros(3))
    joints = doc["joints"]
    order = dfs_order(joints)
    position = {i: k for k, i in enumerate(order)}
    # Pinocchio adds a mimic joint after the joint it follows
    if any("mimic" in j and position[j["mimic"]["joint"]] > position[i] for i, j in enumerate(joints)):
        order = list(range(len(joints)))
    ids = [None] * len(joints)
    for i in order:
        j = joints[i]
        parent = 0 if j["parent"] < 0 else ids[j["parent"]]
        jm = joint_model(j)
        if "mimic" in j:
            primary = ids[j["mimic"]["joint"]]
            pj = model.joints[primary]
            jm.setIndexes(primary, pj.idx_q, pj.idx_v)
            jm = pin.JointModelMimic(jm, j["mimic"]["multiplier"], j["mimic"]["offset"])
        jid = model.addJoint(parent, jm, se3(j["placement"]), j["name"])
        inertia = pin.Inertia(j["mass"], np.asarray(j["com"]), np.asarray(j["inertia"]))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        ids[i] = jid
    fid = model.addFrame(
        pin.Frame("tool", ids[doc["tool_body"]], se3(doc["tool_placement"]), pin.FrameType.OP_FRAME)
    )
    return model, fid


def build_urdf(doc):
    model = pin.buildModelFromUrdf(doc["urdf"], pin.JointModelFreeFlyer(), mimic=bool(doc.get("mimic")))
    model.gravity = pin.Motion(np.asarray(doc["gravity"]), np.zeros(3))
    name = doc["tool_frame"]
    order = [pin.FrameType.BODY, pin.FrameType.FIXED_JOINT, pin.FrameType.OP_FRAME]
    found = [(order.index(f.type), i) for i, f in enumerate(model.frames) if f.name == name and f.type in order]
    if not found:
        raise ValueError(f"no frame named {name}")
    return model, min(found)[1]


def mimic_friction(doc, model):
    """The damping and friction of a URDF's mimic joints, which Pinocchio's
    model keeps nowhere (a mimic joint has no velocity of its own): per
    followed velocity index, `(multiplier, damping, friction)`."""
    import xml.etree.ElementTree as ET
    out = []
    if not doc.get("mimic"):
        return out
    for j in ET.parse(doc["urdf"]).getroot().findall("joint"):
        m, dyn = j.find("mimic"), j.find("dynamics")
        if m is None or dyn is None or j.get("type") == "fixed":
            continue
        jid = model.getJointId(m.get("joint"))
        if jid >= model.njoints:
            continue
        k = float(m.get("multiplier", "1"))
        out.append((model.joints[jid].idx_v, k, float(dyn.get("damping", "0")), float(dyn.get("friction", "0"))))
    return out


def joint_friction(model, extra, v):
    """The joint friction kinodyn's equation of motion has and Pinocchio's
    rnea and aba leave out: the URDF's damping and friction per velocity,
    and a mimic joint's, times its multiplier, on the joint it follows."""
    f = np.asarray(model.damping) * v + np.asarray(model.friction) * np.sign(v)
    for iv, k, damping, coulomb in extra:
        rate = k * v[iv]
        f[iv] += k * (damping * rate + coulomb * np.sign(rate))
    return f


def maps(model, doc):
    """(kinodyn q -> Pinocchio q function, permutation p with v_pin[p[k]] = v_kd[k])."""
    entries = []
    perm = np.zeros(doc["nv"], dtype=int)
    for e in doc["index"]:
        jid = model.getJointId(e["name"])
        if jid >= model.njoints:
            raise ValueError(f"Pinocchio has no joint {e['name']}")
        jm = model.joints[jid]
        entries.append((e, jm))
        for k in range(jm.nv):
            perm[e["idx_v"] + k] = jm.idx_v + k
    if model.nv != doc["nv"]:
        raise ValueError(f"nv: Pinocchio {model.nv}, kinodyn {doc['nv']}")

    def q_pin(q):
        out = np.zeros(model.nq)
        for e, jm in entries:
            a, b = e["idx_q"], jm.idx_q
            t = e["type"]
            if t == "free_flyer":
                out[b:b + 3] = q[a:a + 3]
                out[b + 3:b + 6] = q[a + 4:a + 7]
                out[b + 6] = q[a + 3]
            elif t == "spherical":
                out[b:b + 3] = q[a + 1:a + 4]
                out[b + 3] = q[a]
            elif jm.nq == 2 and t == "revolute":  # continuous: (cos, sin)
                out[b], out[b + 1] = math.cos(q[a]), math.sin(q[a])
            else:
                out[b:b + jm.nq] = q[a:a + jm.nq]
        return out

    return q_pin, perm


def reference(model, fid, perm, mimic, extra, q, v, a, tau=None):
    """Pinocchio's tool pose, frame Jacobian, M, rnea and (given `tau`)
    forward dynamics at one state, in kinodyn's velocity order; velocities
    and forces come in and go out in Pinocchio's order before `perm`."""
    # a fresh Data per state: Pinocchio 4.1's crba on a model with mimic
    # joints reads values an earlier rnea left in its Data
    data = model.createData()
    nv = model.nv
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    ref = {"tool pose": data.oMf[fid].homogeneous.copy()}
    jac = np.asarray(pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED))
    ref["jacobian"] = jac.reshape(6, nv)[:, perm]
    if mimic:
        # Pinocchio 4.1's crba disagrees with its own rnea on models whose
        # mimic joints have multi-DoF joints between them and the joints
        # they follow; the columns of M from rnea, M e_k = rnea(q, 0, e_k)
        # - rnea(q, 0, 0), are its mass matrix there
        z = np.zeros(nv)
        b = np.asarray(pin.rnea(model, data, q, z, z)).reshape(nv).copy()
        m = np.zeros((nv, nv))
        for k in range(nv):
            e = np.zeros(nv)
            e[k] = 1.0
            m[:, k] = np.asarray(pin.rnea(model, data, q, z, e)).reshape(nv) - b
        m = 0.5 * (m + m.T)
    else:
        m = np.asarray(pin.crba(model, data, q)).reshape(nv, nv)
        m = np.triu(m) + np.triu(m, 1).T
    ref["mass matrix"] = m[np.ix_(perm, perm)]
    # kinodyn's equation of motion has the URDF's joint damping and
    # friction, Pinocchio's rnea and aba leave them out
    friction = joint_friction(model, extra, v)
    ref["rnea"] = (np.asarray(pin.rnea(model, data, q, v, a)).reshape(nv) + friction)[perm]
    if tau is not None:
        if mimic:
            nle = np.asarray(pin.nonLinearEffects(model, data, q, v)).reshape(nv)
            qdd = np.linalg.solve(m, tau - friction - nle)
        else:
            qdd = pin.aba(model, data, q, v, tau - friction)
        ref["aba"] = np.asarray(qdd).reshape(nv)[perm]
    return ref


def relative_error(got, ref):
    """Normwise: the largest difference relative to the largest entry (NaN,
    a non-finite kinodyn value, fails every tolerance)."""
    return float(np.abs(got - ref).max() / max(1.0, float(np.abs(ref).max()))) if ref.size else 0.0


def load_model(doc):
    model, fid = build_mixed(doc) if doc["kind"] == "mixed" else build_urdf(doc)
    q_pin, perm = maps(model, doc)
    mimic = bool(doc.get("mimic")) or any("mimic" in j for j in doc.get("joints", []))
    return model, fid, q_pin, perm, mimic, mimic_friction(doc, model)


def pinocchio_state(model, q_pin, perm, st):
    q = q_pin(np.asarray(st["q"]))
    v, a, tau = np.zeros(model.nv), np.zeros(model.nv), np.zeros(model.nv)
    v[perm], a[perm], tau[perm] = st["v"], st["a"], st["tau"]
    return q, v, a, tau


def compare(path, tol, worst):
    with open(path) as f:
        doc = json.load(f)
    kind = doc["kind"]
    model, fid, q_pin, perm, mimic, extra = load_model(doc)
    # a joint that moves no mass: forward dynamics is undefined
    singular = bool(doc.get("singular_mass"))
    failures = []
    for s, st in enumerate(doc["states"]):
        q, v, a, tau = pinocchio_state(model, q_pin, perm, st)
        ref = reference(model, fid, perm, mimic, extra, q, v, a, None if singular else tau)
        # a non-finite kinodyn value is JSON null: NaN here, and a failure
        got = {
            "tool pose": np.asarray(st["tool_pose"], dtype=float),
            "jacobian": np.asarray(st["jacobian"], dtype=float).reshape(6, -1),
            "mass matrix": np.asarray(st["mass_matrix"], dtype=float).reshape(model.nv, model.nv),
            "rnea": np.asarray(st["rnea"], dtype=float),
            "aba": np.asarray(st["aba"], dtype=float),
        }
        for name, r in ref.items():
            e = relative_error(got[name], np.asarray(r))
            key = (kind, name)
            worst[key] = max(worst.get(key, 0.0), e)
            if not e <= tol:
                failures.append((os.path.basename(path), name, s, e))
    # one line per file and quantity: how many states, the worst
    out = {}
    for f, name, s, e in failures:
        n, worst_state, worst_e = out.get((f, name), (0, s, 0.0))
        out[(f, name)] = (n + 1, s if e > worst_e else worst_state, max(e, worst_e))
    return [
        f"{f}: {name} differs in {n} of {len(doc['states'])} states, by up to {e:.3e} (relative, state {s})"
        for (f, name), (n, s, e) in sorted(out.items())
    ]


def check_cli(path, kinodyn, tol, worst):
    """The `kinodyn` command line on a URDF robot with --floating-base: fk,
    jacobian and (unless M is singular, which `dynamics` refuses)
    dynamics --json at the file's first state, against Pinocchio."""
    with open(path) as f:
        doc = json.load(f)
    model, fid, q_pin, perm, mimic, extra = load_model(doc)
    st = doc["states"][0]
    q, v, a, _ = pinocchio_state(model, q_pin, perm, st)
    base = [kinodyn, "--robot", doc["urdf"], "--floating-base", "--ignore-limits", "--json",
            "--q", ",".join(repr(x) for x in st["q"])]
    for p in doc.get("package_paths", []):
        base += ["--package-path", p]

    def run(cmd, extra_args=()):
        out = subprocess.run([base[0], cmd] + base[1:] + list(extra_args), capture_output=True, text=True)
        if out.returncode != 0:
            raise RuntimeError(f"kinodyn {cmd} failed: {out.stderr.strip()}")
        return json.loads(out.stdout)

    ref = reference(model, fid, perm, mimic, extra, q, v, a)
    got = {
        "tool pose": np.asarray(run("fk")["T"], dtype=float).reshape(4, 4),
        "jacobian": np.asarray(run("jacobian")["geometric"], dtype=float).reshape(6, model.nv),
    }
    if not doc.get("singular_mass"):
        rates = ["--qd", ",".join(repr(x) for x in st["v"]), "--qdd", ",".join(repr(x) for x in st["a"])]
        dyn = run("dynamics", rates)
        got["mass matrix"] = np.asarray(dyn["M"], dtype=float).reshape(model.nv, model.nv)
        got["rnea"] = np.asarray(dyn["tau_rnea"], dtype=float)
    failures = []
    for name, g in got.items():
        e = relative_error(g, np.asarray(ref[name]))
        worst[("urdf", "cli " + name)] = max(worst.get(("urdf", "cli " + name), 0.0), e)
        if not e <= tol:
            failures.append(f"{os.path.basename(path)}: cli {name} differs by {e:.3e} (relative)")
    return failures


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--tol", type=float, default=1e-9)
    ap.add_argument("--kinodyn", help="the kinodyn binary: also check its fk, jacobian and dynamics --json on the URDF robots")
    args = ap.parse_args()
    files = sorted(glob.glob(os.path.join(args.dir, "*.json")))
    if not files:
        print(f"pinocchio_joints: no files in {args.dir}", file=sys.stderr)
        return 2
    worst = {}
    failures = []
    for p in files:
        try:
            failures += compare(p, args.tol, worst)
            if args.kinodyn:
                with open(p) as f:
                    if json.load(f)["kind"] == "urdf":
                        failures += check_cli(p, args.kinodyn, args.tol, worst)
        except (ValueError, KeyError, OSError, RuntimeError) as e:
            failures.append(f"{os.path.basename(p)}: {e}")
    kinds = {}
    for p in files:
        with open(p) as f:
            k = json.load(f)["kind"]
        kinds[k] = kinds.get(k, 0) + 1
    print(f"pinocchio_joints: {len(files)} models ({', '.join(f'{n} {k}' for k, n in sorted(kinds.items()))}), "
          f"Pinocchio {pin.__version__}, tolerance {args.tol:g}")
    for (kind, name), e in sorted(worst.items()):
        print(f"  {kind:6} {name:12} max relative error {e:.2e}")
    if failures:
        for f in failures[:40]:
            print("FAILED: " + f, file=sys.stderr)
        if len(failures) > 40:
            print(f"... and {len(failures) - 40} more", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
