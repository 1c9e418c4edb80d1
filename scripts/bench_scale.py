#!/usr/bin/env python3
"""The Stable-BC training step at robot sizes in Python (Debian's python3-torch
1.13, the LibTorch the project links; one thread), as a user would write it,
for scripts/bench_scale.sh to compare with stablebc_bench's scale_step:

    /usr/bin/python3 scripts/bench_scale.py --route reference --nx 14 --ny 3 --batch 256 --form stable_bc

Routes: `reference` (the paper's reference recipe: one autograd.grad with
create_graph per row of the Jacobian, eigvals on every sample),
`functorch` (vmap(jacrev(policy)), differentiated) and `floor`: what the
step cannot avoid, measured alone (as scripts/bench_gemm_floor.py does for
the paper's step): its matrix products (the forward pass; the Jacobian's
rows' vector-Jacobian products through the three layers, stacked; their
backward, both operands of each product that carries a gradient; the
forward pass's own backward) plus torch.linalg.eigvals forward and backward
on --eigvals samples (the project's count per step). Forms: stable_bc
(x_dot = u, A = dpi/dx, + 0.1 ||dpi/dy||) and stable_bc_mb (double
integrator x = (q, q_dot), u = accelerations, A = [[0, I], [dpi/dq,
dpi/dq_dot]]). Policy 2 x 256 ReLU or tanh, Adam; states and targets N(0, 1).
Prints one JSON line: ms per step (the best of REPS timed blocks) and the
process's peak resident memory.
"""
import argparse
import json
import resource
import time

import torch

torch.set_num_threads(1)


def policy(n_in, nu, tanh):
    torch.manual_seed(1)
    act = torch.nn.Tanh if tanh else torch.nn.ReLU
    return torch.nn.Sequential(torch.nn.Linear(n_in, 256), act(), torch.nn.Linear(256, 256), act(),
                               torch.nn.Linear(256, nu))


def closed_loop_a(jac, nx, form):
    """jac [B, nu, nx + ny] = dpi/ds -> A [B, nx, nx]."""
    if form == 'stable_bc':
        return jac[:, :, :nx]
    m = nx // 2
    a = torch.zeros(jac.shape[0], nx, nx)
    a[:, :m, m:] = torch.eye(m)
    a[:, m:, :] = jac[:, :, :nx]
    return a


def step(net, opt, s, u, nx, form, route):
    x = s.clone().requires_grad_(True)
    out = net(x)
    loss = torch.nn.functional.mse_loss(out, u)
    nu = out.shape[1]
    if route == 'reference':
        jac = torch.zeros(s.shape[0], nu, s.shape[1])
        for i in range(nu):
            jac[:, i, :] = torch.autograd.grad(out[:, i].sum(), x, create_graph=True)[0]
    else:
        from functorch import jacrev, vmap
        jac = vmap(jacrev(net))(s)
    a = closed_loop_a(jac, nx, form)
    loss = loss + 10.0 * torch.relu(torch.linalg.eigvals(a).real).sum()
    if form == 'stable_bc' and s.shape[1] > nx:
        loss = loss + 0.1 * torch.linalg.matrix_norm(jac[:, :, nx:]).mean()
    opt.zero_grad()
    loss.backward()
    opt.step()


def floor_products(batch, n_in, nu, g):
    """The (a, b) pairs of the step's products for a 2 x 256 policy."""
    def r(*shape):
        return torch.randn(*shape, generator=g)

    w1, w2, w3 = r(256, n_in), r(256, 256), r(nu, 256)
    x, h = r(batch, n_in), r(batch, 256)
    rows = batch * nu  # the Jacobian's rows, stacked
    seed, d, e = r(rows, nu), r(rows, 256), r(rows, n_in)
    forward = [(x, w1.t()), (h, w2.t()), (h, w3.t())]
    input_gradient = [(seed, w3), (d, w2), (d, w1)]
    second = [(seed.t(), d), (d.t(), d), (d, w2.t()), (d.t(), e), (e, w1.t())]
    forward_backward = [(r(batch, nu), w3), (r(nu, batch), h), (h, w2), (r(256, batch), h), (r(256, batch), x)]
    return forward + input_gradient + second + forward_backward


def floor_ms(a, nu, reps):
    g = torch.Generator().manual_seed(3)
    pairs = floor_products(a.batch, a.nx + a.ny, nu, g)
    mats = torch.randn(max(a.eigvals, 1), a.nx, a.nx, generator=g)

    def products():
        for x, y in pairs:
            x @ y

    def eig():
        m = mats.clone().requires_grad_(True)
        torch.relu(torch.linalg.eigvals(m).real).sum().backward()

    def best_of(f, skip):
        if skip:
            return 0.0
        f()
        t0 = time.perf_counter()
        f()
        n = max(1, int(a.seconds / max(time.perf_counter() - t0, 1e-6)))
        best = float('inf')
        for _ in range(reps):
            t0 = time.perf_counter()
            for _ in range(n):
                f()
            best = min(best, (time.perf_counter() - t0) / n * 1e3)
        return best

    return best_of(products, False), best_of(eig, a.eigvals == 0)


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--route', choices=['reference', 'functorch', 'floor'], required=True)
    p.add_argument('--eigvals', type=int, default=0, help='floor: samples through eigvals per step')
    p.add_argument('--form', choices=['stable_bc', 'stable_bc_mb'], default='stable_bc')
    p.add_argument('--nx', type=int, required=True)
    p.add_argument('--ny', type=int, default=3)
    p.add_argument('--batch', type=int, default=256)
    p.add_argument('--tanh', action='store_true')
    p.add_argument('--seconds', type=float, default=1.0, help='timed seconds per block')
    p.add_argument('--reps', type=int, default=3)
    p.add_argument('--threads', type=int, default=1, help='torch.set_num_threads (the step is timed on one by default)')
    a = p.parse_args()
    if a.threads < 1:
        p.error('--threads must be at least 1')
    torch.set_num_threads(a.threads)
    if a.form == 'stable_bc_mb' and a.nx % 2:
        p.error('the double integrator needs an even --nx')
    nu = a.nx if a.form == 'stable_bc' else a.nx // 2
    if a.route == 'floor':
        gemm, eig = floor_ms(a, nu, a.reps)
        peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(json.dumps({'route': 'floor', 'form': a.form, 'nx': a.nx, 'ny': a.ny, 'batch': a.batch,
                          'tanh': a.tanh, 'eigvals': a.eigvals, 'products_ms': gemm, 'eigvals_ms': eig,
                          'ms_per_step': gemm + eig, 'peak_rss_mb': peak_mb}))
        return
    net = policy(a.nx + a.ny, nu, a.tanh)
    opt = torch.optim.Adam(net.parameters(), lr=1e-4)
    g = torch.Generator().manual_seed(2)
    s = torch.randn(a.batch, a.nx + a.ny, generator=g)
    u = torch.randn(a.batch, nu, generator=g)
    t0 = time.perf_counter()
    step(net, opt, s, u, a.nx, a.form, a.route)  # warm-up, and the size of a block
    one = time.perf_counter() - t0
    n = max(1, int(a.seconds / max(one, 1e-6)))
    best = float('inf')
    for _ in range(a.reps):
        t0 = time.perf_counter()
        for _ in range(n):
            step(net, opt, s, u, a.nx, a.form, a.route)
        best = min(best, (time.perf_counter() - t0) / n * 1e3)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({'route': a.route, 'form': a.form, 'nx': a.nx, 'ny': a.ny, 'batch': a.batch,
                      'tanh': a.tanh, 'threads': a.threads, 'ms_per_step': best, 'steps_per_block': n,
                      'peak_rss_mb': peak_mb}))


if __name__ == '__main__':
    main()
