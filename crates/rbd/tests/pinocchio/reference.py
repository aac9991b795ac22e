#!/usr/bin/env python3
"""Reference values of brazo-rbd's algorithms, computed by Pinocchio.

Builds random kinematic trees (serial and branched, revolute and prismatic joints about any
axis, any origin, bodies with a random inertia) and a double pendulum with Pinocchio's own API,
evaluates M (CRBA), the bias C(q, dq) dq + g (RNEA), g, ABA, the Coriolis matrix and the
potential energy at random states, and writes them with the trees to reference.json, which
`tests/pinocchio.rs` reads: the tests need no Python.

    python3 -m venv V && V/bin/pip install pin
    V/bin/python crates/rbd/tests/pinocchio/reference.py

It also reads the bundled arms (`assets/robots/*.urdf`) with Pinocchio's URDF parser and writes
the same quantities to urdf_reference.json, which `tests/urdf.rs` compares brazo-rbd's URDF
reader with.
"""

import json
import pathlib

import numpy as np
import pinocchio as pin

OUT = pathlib.Path(__file__).with_name("reference.json")
URDF_OUT = pathlib.Path(__file__).with_name("urdf_reference.json")
ROBOTS = pathlib.Path(__file__).resolve().parents[4] / "assets" / "robots"
# The bundled arms and the joints each locks (name, value): Panda's fingers (a mimic pair).
URDFS = [
    ("double_pendulum.urdf", []),
    ("ur5.urdf", []),
    ("panda.urdf", [("panda_finger_joint1", 0.01), ("panda_finger_joint2", 0.01)]),
    ("so101.urdf", []),
]


def rotation(rng):
    return pin.rpy.rpyToMatrix(*rng.uniform(-3.0, 3.0, 3))


def random_inertia(rng):
    a, b = rng.uniform(0.01, 0.2, 2)
    c = rng.uniform(abs(a - b) + 1e-3, a + b)
    r = rotation(rng)
    return r @ np.diag([a, b, c]) @ r.T


def random_tree(rng, n, branched):
    joints = []
    for k in range(n):
        if k == 0:
            parent = -1
        elif branched:
            parent = int(rng.integers(-1, k))
        else:
            parent = k - 1
        axis = rng.uniform(-1.0, 1.0, 3)
        joints.append({
            "name": f"j{k}",
            "parent": parent,
            "kind": "prismatic" if rng.uniform() < 0.25 else "revolute",
            "rotation": rotation(rng).tolist(),
            "translation": rng.uniform(-0.4, 0.4, 3).tolist(),
            "axis": (axis / np.linalg.norm(axis)).tolist(),
            "mass": float(rng.uniform(0.2, 3.0)),
            "com": rng.uniform(-0.2, 0.2, 3).tolist(),
            "inertia": random_inertia(rng).tolist(),
        })
    return depth_first(joints)


def depth_first(joints):
    """The tree in depth-first order: Pinocchio's algorithms take a joint's subtree to be the
    joints that follow it up to the next one outside (a URDF's order); brazo-rbd needs only
    parents before children, so both read the same tree in this order."""
    children = {k: [c for c, j in enumerate(joints) if j["parent"] == k] for k in range(-1, len(joints))}
    order = []

    def visit(k):
        for c in children[k]:
            order.append(c)
            visit(c)

    visit(-1)
    index = {old: new for new, old in enumerate(order)}
    out = []
    for old in order:
        j = dict(joints[old])
        j["parent"] = -1 if j["parent"] < 0 else index[j["parent"]]
        j["name"] = f"j{index[old]}"
        out.append(j)
    return out


def double_pendulum():
    def link(name, parent, z):
        return {
            "name": name, "parent": parent, "kind": "revolute",
            "rotation": np.eye(3).tolist(), "translation": [0.0, 0.0, z],
            "axis": [0.0, 1.0, 0.0], "mass": 1.0, "com": [0.0, 0.0, -0.5],
            "inertia": (np.diag([1.0, 1.0, 0.0]) / 12.0 * 1.0).tolist(),
        }
    return [link("shoulder", -1, 0.0), link("elbow", 0, -1.0)]


def pinocchio_model(joints, gravity):
    model = pin.Model()
    model.gravity = pin.Motion(np.array(gravity), np.zeros(3))
    ids = []
    for j in joints:
        parent = 0 if j["parent"] < 0 else ids[j["parent"]]
        axis = np.array(j["axis"])
        jm = (pin.JointModelRevoluteUnaligned(axis) if j["kind"] == "revolute"
              else pin.JointModelPrismaticUnaligned(axis))
        placement = pin.SE3(np.array(j["rotation"]), np.array(j["translation"]))
        jid = model.addJoint(parent, jm, placement, j["name"])
        inertia = pin.Inertia(j["mass"], np.array(j["com"]), np.array(j["inertia"]))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        ids.append(jid)
    return model


def evaluate(model, rng, states):
    data = model.createData()
    n = model.nv
    out = []
    for _ in range(states):
        q = rng.uniform(-2.0, 2.0, n)
        dq = rng.uniform(-3.0, 3.0, n)
        tau = rng.uniform(-5.0, 5.0, n)
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        out.append({
            "q": q.tolist(), "dq": dq.tolist(), "tau": tau.tolist(),
            "m": m.tolist(),
            "bias": pin.rnea(model, data, q, dq, np.zeros(n)).tolist(),
            "g": pin.computeGeneralizedGravity(model, data, q).tolist(),
            "ddq": pin.aba(model, data, q, dq, tau).tolist(),
            "c": pin.computeCoriolisMatrix(model, data, q, dq).tolist(),
            "potential": float(pin.computePotentialEnergy(model, data, q)),
        })
    return out


def urdf_reference(rng):
    out = []
    for file, lock in URDFS:
        full = pin.buildModelFromUrdf(str(ROBOTS / file))
        q_lock = pin.neutral(full)
        for name, value in lock:
            q_lock[full.joints[full.getJointId(name)].idx_q] = value
        ids = [full.getJointId(name) for name, _ in lock]
        model = pin.buildReducedModel(full, ids, q_lock) if ids else full
        data = model.createData()
        names = [model.names[i] for i in range(1, model.njoints)]
        states = []
        for _ in range(4):
            theta = rng.uniform(-2.0, 2.0, model.nv)
            q = np.zeros(model.nq)
            for k in range(1, model.njoints):
                jm = model.joints[k]
                if jm.nq == 2:  # continuous: (cos, sin)
                    q[jm.idx_q:jm.idx_q + 2] = [np.cos(theta[jm.idx_v]), np.sin(theta[jm.idx_v])]
                else:
                    q[jm.idx_q] = theta[jm.idx_v]
            dq = rng.uniform(-3.0, 3.0, model.nv)
            tau = rng.uniform(-5.0, 5.0, model.nv)
            m = pin.crba(model, data, q)
            m = np.triu(m) + np.triu(m, 1).T
            states.append({
                "q": theta.tolist(), "dq": dq.tolist(), "tau": tau.tolist(), "m": m.tolist(),
                "bias": pin.rnea(model, data, q, dq, np.zeros(model.nv)).tolist(),
                "g": pin.computeGeneralizedGravity(model, data, q).tolist(),
                "ddq": pin.aba(model, data, q, dq, tau).tolist(),
            })
        out.append({"file": file, "lock": lock, "joints": names, "states": states})
    lines = ",\n".join(json.dumps(m, separators=(",", ":")) for m in out)
    URDF_OUT.write_text(f'{{"pinocchio":"{pin.__version__}","robots":[\n{lines}\n]}}\n')
    print(f"{URDF_OUT}: {len(out)} bundled arms")


def main():
    rng = np.random.default_rng(20261221)
    gravity = [0.0, 0.0, -9.81]
    trees = [("double_pendulum", double_pendulum())]
    for n in range(1, 13):
        trees.append((f"serial{n}", random_tree(rng, n, False)))
        trees.append((f"branched{n}", random_tree(rng, n, True)))
    models = []
    for name, joints in trees:
        model = pinocchio_model(joints, gravity)
        models.append({"name": name, "gravity": gravity, "joints": joints,
                       "states": evaluate(model, rng, 4)})
    # One model a line, every float in full (repr round-trips).
    lines = ",\n".join(json.dumps(m, separators=(",", ":")) for m in models)
    OUT.write_text(f'{{"pinocchio":"{pin.__version__}","models":[\n{lines}\n]}}\n')
    print(f"{OUT}: {len(models)} models, Pinocchio {pin.__version__}")
    urdf_reference(np.random.default_rng(20261222))


if __name__ == "__main__":
    main()
