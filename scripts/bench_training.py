#!/usr/bin/env python3
"""A whole Stable-BC training in Python as the paper's reference would write
it (Debian's python3-torch 1.13; one thread), for comparing the project's
`stablebc train` on the same data and settings (issue 30):

    build/stablebc collect --task arm_acceleration --demos 20 --format robomimic --out acc20.hdf5
    /usr/bin/python3 scripts/bench_training.py acc20.hdf5 --epochs 4000
    /usr/bin/time build/stablebc train --task arm_acceleration --data acc20.hdf5 --alg stable_bc --epochs 4000

The settings are the arm_acceleration task's (src/tasks/arm_task.cpp): 2 x 256
ReLU on inputs standardised by the data's mean and std, Adam 1e-3, batches of
rows / 10 drawn by a shuffle each epoch, MSE plus 1.0 times the batch mean of
sum_i ReLU(Re eig_i(A)), A = [[0, I], [dpi/dq, dpi/dq_dot]] for x = (q, q_dot)
(model-based, the double integrator), the Jacobian one autograd.grad with
create_graph per action, eigvals on every sample. Prints one JSON line: the
seconds of the training loop, the final MSE and the last epoch's unstable share.
"""
import argparse
import json
import time

import h5py
import torch

torch.set_num_threads(1)


def load(path):
    with h5py.File(path, 'r') as f:
        # the keys the file names for x, y and u (collect --format robomimic writes them)
        kx, ky, ku = str(f['data'].attrs['stablebc_keys']).split(';')
        demos = sorted(f['data'].keys(), key=lambda k: int(k.split('_')[1]))

        def part(key):
            return torch.cat([torch.from_numpy(f[f'data/{d}/{key}'][()]) for d in demos])
        x, y, u = part(kx), part(ky), part(ku)
    return x.float(), y.float(), u.float()


def main():
    p = argparse.ArgumentParser()
    p.add_argument('data')
    p.add_argument('--epochs', type=int, default=4000)
    p.add_argument('--lam', type=float, default=1.0)
    a = p.parse_args()
    x, y, u = load(a.data)
    nx, nu = x.shape[1], u.shape[1]
    m = nx // 2
    s = torch.cat([x, y], 1)
    mean, std = s.mean(0), s.std(0).clamp_min(1e-8)
    torch.manual_seed(0)
    net = torch.nn.Sequential(torch.nn.Linear(s.shape[1], 256), torch.nn.ReLU(), torch.nn.Linear(256, 256),
                              torch.nn.ReLU(), torch.nn.Linear(256, nu))
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    rows = s.shape[0]
    batch = max(1, rows // 10)
    g = torch.Generator().manual_seed(1)
    t0 = time.perf_counter()
    for epoch in range(a.epochs):
        order = torch.randperm(rows, generator=g)
        unstable = 0
        for start in range(0, rows - batch + 1, batch):
            idx = order[start:start + batch]
            xs = s[idx].clone().requires_grad_(True)
            out = net((xs - mean) / std)
            loss = torch.nn.functional.mse_loss(out, u[idx])
            jac = torch.zeros(batch, nu, s.shape[1])
            for i in range(nu):
                jac[:, i, :] = torch.autograd.grad(out[:, i].sum(), xs, create_graph=True)[0]
            A = torch.zeros(batch, nx, nx)
            A[:, :m, m:] = torch.eye(m)
            A[:, m:, :] = jac[:, :, :nx]
            re = torch.linalg.eigvals(A).real
            unstable += int((re.max(1).values >= 0).sum())
            loss = loss + a.lam * torch.relu(re).sum(1).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    seconds = time.perf_counter() - t0
    with torch.no_grad():
        mse = float(torch.nn.functional.mse_loss(net((s - mean) / std), u))
    print(json.dumps({'impl': 'python_reference', 'epochs': a.epochs, 'rows': rows, 'batch': batch,
                      'seconds': seconds, 'final_mse': mse, 'last_epoch_unstable': unstable / (10 * batch)}))


if __name__ == '__main__':
    main()
