#!/usr/bin/env python3
"""The matrix products alone of one model-free Stable-BC step on the
intersection policy (4-64-64-2 ReLU, the Jacobian one action at a time, the
double backward), at a batch of B rows, on one thread: a floor for the step's
time under autograd, which adds its elementwise passes and bookkeeping to
these products. Compare with build/stablebc_bench's train_step/stable_bc/B in
the same run:

    python3 scripts/bench_gemm_floor.py 1000
    build/stablebc_bench --benchmark_filter='train_step/stable_bc/1000$'

The shapes follow the graph: the forward pass; per action, the input
gradient through the three layers; the backward of those (both operands of
each product that carries a gradient); the forward pass's own backward.
Prints the CPU milliseconds of the products and their GFLOP/s.
"""
import sys
import time

import torch

torch.set_num_threads(1)


def products(batch):
    g = torch.Generator().manual_seed(0)

    def r(*shape):
        return torch.randn(*shape, generator=g)

    w1, w2, w3 = r(64, 4), r(64, 64), r(2, 64)
    x, h, d, e, seed = r(batch, 4), r(batch, 64), r(batch, 64), r(batch, 4), r(batch, 2)
    forward = [(x, w1.t()), (h, w2.t()), (h, w3.t())]
    input_gradient = [(seed, w3), (d, w2), (d, w1)]
    # backward of the input gradient: weight and incoming-gradient operands
    second = [(seed.t(), d), (d.t(), d), (d, w2.t()), (d.t(), e), (e, w1.t())]
    forward_backward = [(seed, w3), (seed.t(), h), (d, w2), (d.t(), h), (d.t(), x)]
    return forward + 2 * input_gradient + 2 * second + forward_backward


def main():
    batch = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
    pairs = products(batch)
    flops = sum(2 * a.shape[0] * a.shape[1] * b.shape[1] for a, b in pairs)
    for _ in range(20):
        for a, b in pairs:
            a @ b
    best = float("inf")
    n = 200
    for _ in range(5):
        t0 = time.process_time()
        for _ in range(n):
            for a, b in pairs:
                a @ b
        best = min(best, (time.process_time() - t0) / n)
    print(f"gemm_floor/stable_bc/{batch}  {best * 1e3:.3f} ms CPU  {len(pairs)} products  "
          f"{flops / 1e6:.1f} MFLOP  {flops / best / 1e9:.1f} GFLOP/s")


if __name__ == "__main__":
    main()
