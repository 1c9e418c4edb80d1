#!/usr/bin/env python3
"""Times the reference-style Stable-BC training step in Python (Debian's
python3-torch, the same LibTorch 1.13.1 the project links), one thread, on the
intersection policy 4-64-64-2, so stablebc_bench's figures can be compared on
the same machine and BLAS:

    python3 scripts/bench_reference.py            # prints ms per step per batch
    build/stablebc_bench --benchmark_filter=train_step

The step follows the paper's reference recipe as described in
shared/spec/TASKS.md: the Jacobian d pi / d(x, y) one action dimension at a
time with autograd (create_graph=True) written into a zero tensor, Re(eigvals)
of A1 through ReLU summed over the batch, the mean Frobenius norm of A2, Adam.
"""
import time
import torch

torch.set_num_threads(1)


def make_policy():
    torch.manual_seed(1)
    net = torch.nn.Sequential(torch.nn.Linear(4, 64), torch.nn.ReLU(), torch.nn.Linear(64, 64),
                              torch.nn.ReLU(), torch.nn.Linear(64, 2))
    for m in net:
        if isinstance(m, torch.nn.Linear):
            torch.nn.init.xavier_uniform_(m.weight)
            torch.nn.init.zeros_(m.bias)
    return net


def step(net, opt, s, u, stable):
    x = s.clone().requires_grad_(True)
    out = net(x)
    loss = torch.nn.functional.mse_loss(out, u)
    if stable:
        jac = torch.zeros(s.shape[0], 2, 4)
        for i in range(2):
            jac[:, i, :] = torch.autograd.grad(out[:, i].sum(), x, create_graph=True)[0]
        eig = torch.relu(torch.linalg.eigvals(jac[:, :, :2]).real).sum()
        a2 = torch.linalg.matrix_norm(jac[:, :, 2:]).mean()
        loss = loss + 10.0 * eig + 0.1 * a2
    opt.zero_grad()
    loss.backward()
    opt.step()


def main():
    g = torch.Generator().manual_seed(2)
    for stable in (False, True):
        for batch in (10, 200, 1000):
            net = make_policy()
            opt = torch.optim.Adam(net.parameters(), lr=1e-4)
            s = torch.rand(batch, 4, generator=g) * 20 - 10
            u = torch.rand(batch, 2, generator=g) * 2 - 1
            for _ in range(20):
                step(net, opt, s, u, stable)
            n = max(50, int(2000 / (1 + batch / 50)))
            best = float('inf')
            for _ in range(5):  # median-like: keep the best of 5 repetitions
                t0 = time.perf_counter()
                for _ in range(n):
                    step(net, opt, s, u, stable)
                best = min(best, (time.perf_counter() - t0) / n * 1e3)
            print(f"reference_step/{'stable_bc' if stable else 'bc'}/{batch}  {best:.3f} ms")


if __name__ == '__main__':
    main()
