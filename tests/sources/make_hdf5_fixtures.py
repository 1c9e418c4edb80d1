"""Writes the HDF5 fixtures of tests/sources/test_data_source.cpp with h5py,
in the layouts robomimic, D4RL and Minari document, and beside each good file
the dataset it must load as, in the project's CSV (17 significant digits):

    python3 make_hdf5_fixtures.py OUTDIR

robomimic.hdf5  12 demos (demo_0 .. demo_11: sorted by number, not name), obs
                keys of float64, float32 and a uint8 image, next_obs, actions,
                rewards, dones, states, env_args, mask/train and mask/valid
d4rl.hdf5       flat observations/actions/rewards/terminals/timeouts/infos;
                the last episode is cut short (no end flag)
minari.hdf5     episode_K groups with N + 1 observations
bad_*.hdf5      one defect each (see BAD below)
"""
import json
import sys

import h5py
import numpy as np

out = sys.argv[1]
rng = np.random.default_rng(7)


def save_csv(path, episodes):
    """episodes: list of (x, y, u) arrays; rows numbered t = 0.. per episode."""
    nx, ny, nu = (episodes[0][k].shape[1] for k in range(3))
    head = ["episode", "t"] + [f"x{i}" for i in range(nx)] + [f"y{i}" for i in range(ny)] + [f"u{i}" for i in range(nu)]
    with open(path, "w") as f:
        f.write(",".join(head) + "\n")
        for e, (x, y, u) in enumerate(episodes):
            for t in range(x.shape[0]):
                vals = [repr(float(v)) for v in np.concatenate([x[t], y[t], u[t]])]
                f.write(",".join([str(e), str(t)] + vals) + "\n")


# ---- robomimic ------------------------------------------------------------------
def robomimic(path, demos=12, defect=None):
    episodes = []
    with h5py.File(path, "w") as f:
        data = f.create_group("data")
        env_args = {"env_name": "Lift", "type": 1, "env_kwargs": {"robots": ["Panda"], "control_freq": 20}}
        data.attrs["env_args"] = json.dumps(env_args)
        total = 0
        for i in range(demos):
            n = 5 + (i * 3) % 7
            if defect == "zero_steps" and i == 2:
                n = 0
            g = data.create_group(f"demo_{i}")
            q = rng.normal(size=(n, 7))
            obj = rng.normal(size=(n, 3)).astype(np.float32)
            act = rng.normal(size=(n, 7))
            if defect == "nan" and i == 3:
                q[4, 2] = np.nan
            if defect == "inf" and i == 3:
                obj[1, 0] = np.inf
            g.attrs["num_samples"] = n
            g.create_dataset("obs/robot0_joint_pos", data=q)
            g.create_dataset("obs/object", data=obj)
            g.create_dataset("obs/agentview_image", data=rng.integers(0, 255, size=(n, 8, 8, 3), dtype=np.uint8))
            g.create_dataset("obs/robot0_gripper_qpos", data=rng.integers(0, 5, size=(n, 2), dtype=np.int64))
            g.create_dataset("obs/contact", data=rng.integers(0, 2, size=(n,)).astype(bool))
            g.create_dataset("obs/label", data=np.array([b"grasp"] * n, dtype="S8"))
            g.create_dataset("obs/pose3d", data=rng.normal(size=(n, 2, 2)))
            compound = np.zeros(n, dtype=[("a", "f8"), ("b", "f8")])
            g.create_dataset("obs/compound", data=compound)
            vlen = g.create_dataset("obs/ragged", shape=(n,), dtype=h5py.vlen_dtype(np.float64))
            for r in range(n):
                vlen[r] = np.arange(r + 1, dtype=np.float64)
            g.create_dataset("next_obs/robot0_joint_pos", data=np.concatenate([q[1:], q[-1:]]) if n else q)
            g.create_dataset("next_obs/object", data=np.concatenate([obj[1:], obj[-1:]]) if n else obj)
            actions = act[:-1] if defect == "short_actions" and i == 1 else act
            g.create_dataset("actions", data=actions)
            g.create_dataset("rewards", data=np.zeros(n))
            dones = np.zeros(n, dtype=np.int64)
            if n:
                dones[-1] = 1
            g.create_dataset("dones", data=dones)
            g.create_dataset("states", data=np.concatenate([q, obj.astype(np.float64)], axis=1))
            total += n
            episodes.append((q, obj.astype(np.float64), act))
        data.attrs["total"] = total
        if defect != "no_mask":
            f.create_dataset("mask/train", data=np.array([f"demo_{i}".encode() for i in range(demos) if i % 3 != 1], dtype="S8"))
            f.create_dataset("mask/valid", data=np.array([f"demo_{i}".encode() for i in range(demos) if i % 3 == 1], dtype="S8"))
    return episodes


eps = robomimic(f"{out}/robomimic.hdf5")
save_csv(f"{out}/robomimic.csv", eps)
save_csv(f"{out}/robomimic_train.csv", [e for i, e in enumerate(eps) if i % 3 != 1])
save_csv(f"{out}/robomimic_first3.csv", eps[:3])
for defect in ["nan", "inf", "short_actions", "zero_steps"]:
    robomimic(f"{out}/bad_{defect}.hdf5", defect=defect)
with h5py.File(f"{out}/bad_zero_demos.hdf5", "w") as f:
    f.create_group("data").attrs["total"] = 0

# A truncated file: the first half of a good one.
with open(f"{out}/robomimic.hdf5", "rb") as f:
    whole = f.read()
with open(f"{out}/bad_truncated.hdf5", "wb") as f:
    f.write(whole[: len(whole) // 2])
with open(f"{out}/bad_not_hdf5.hdf5", "w") as f:
    f.write("episode,t,x0\n0,0,1\n")

# ---- D4RL -----------------------------------------------------------------------
n = 200
obs = rng.normal(size=(n, 11)).astype(np.float32)
act = rng.normal(size=(n, 5)).astype(np.float32)
terminals = np.zeros(n, dtype=bool)
timeouts = np.zeros(n, dtype=bool)
terminals[[17, 90]] = True
timeouts[[49, 150]] = True
with h5py.File(f"{out}/d4rl.hdf5", "w") as f:
    f.create_dataset("observations", data=obs)
    f.create_dataset("actions", data=act)
    f.create_dataset("rewards", data=rng.normal(size=n).astype(np.float32))
    f.create_dataset("terminals", data=terminals)
    f.create_dataset("timeouts", data=timeouts)
    f.create_dataset("infos/qpos", data=rng.normal(size=(n, 6)))
    f.create_dataset("infos/goal", data=rng.normal(size=(n, 2)))
ends = [17, 49, 90, 150, n - 1]
d4rl_eps, start = [], 0
for e in ends:
    rows = slice(start, e + 1)
    d4rl_eps.append((obs[rows, 0:5].astype(np.float64), obs[rows, 5:11].astype(np.float64), act[rows].astype(np.float64)))
    start = e + 1
save_csv(f"{out}/d4rl.csv", d4rl_eps)

# An absurd declared size: 10^12 rows that were never written (a few kB on disk).
with h5py.File(f"{out}/bad_absurd.hdf5", "w") as f:
    f.create_dataset("observations", shape=(10**12, 7), dtype="f8", chunks=(1024, 7))
    f.create_dataset("actions", shape=(10**12, 2), dtype="f8", chunks=(1024, 2))
    f.create_dataset("terminals", shape=(10**12,), dtype=bool, chunks=(4096,))
# D4RL without episode ends.
with h5py.File(f"{out}/bad_no_ends.hdf5", "w") as f:
    f.create_dataset("observations", data=obs)
    f.create_dataset("actions", data=act)

# ---- Minari ---------------------------------------------------------------------
minari_eps = []
with h5py.File(f"{out}/minari.hdf5", "w") as f:
    f.attrs["total_episodes"] = 11
    for k in range(11):
        steps = 4 + k % 5
        g = f.create_group(f"episode_{k}")
        g.attrs["id"] = k
        g.attrs["total_steps"] = steps
        o = rng.normal(size=(steps + 1, 4))
        a = rng.normal(size=(steps, 4))
        g.create_dataset("observations", data=o)
        g.create_dataset("actions", data=a)
        g.create_dataset("rewards", data=np.zeros(steps))
        g.create_dataset("terminations", data=np.eye(1, steps, steps - 1, dtype=bool)[0])
        g.create_dataset("truncations", data=np.zeros(steps, dtype=bool))
        g.create_group("infos")
        minari_eps.append((o[:steps], np.zeros((steps, 0)), a))
save_csv(f"{out}/minari.csv", minari_eps)
print("fixtures written")
