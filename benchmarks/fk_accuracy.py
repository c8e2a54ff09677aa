"""Forward kinematics of each MJCF model against its published DH table, at 1000 random configurations.

    python benchmarks/fk_accuracy.py
"""

import numpy as np, mujoco
from pathtrack.robots import get_robot, build_model, dh_frames
for name in ("two_link", "ur5", "iiwa7"):
    spec = get_robot(name); model = build_model(spec); data = mujoco.MjData(model)
    rng = np.random.default_rng(0); sid = model.site(spec.ee_site).id
    pe = oe = 0.0
    lo, hi = np.maximum(spec.lower, -np.pi*2), np.minimum(spec.upper, np.pi*2)
    for _ in range(1000):
        q = rng.uniform(lo, hi); data.qpos[:spec.dof] = q; mujoco.mj_kinematics(model, data)
        T = dh_frames(spec.dh, q)[-1]
        pe = max(pe, np.abs(data.site_xpos[sid] - T[:3, 3]).max())
        oe = max(oe, np.abs(data.site_xmat[sid].reshape(3, 3) - T[:3, :3]).max())
    print(f"{name}: max |position error| {pe:.1e} m, max |rotation-matrix error| {oe:.1e} over 1000 random configurations")
