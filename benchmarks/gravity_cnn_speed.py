"""Inference speed of the gravity CNN (navzoo/estimators/attitude/gravity_net.py) on one torch thread.

Times the network forward pass at batch 1 in eval mode without gradients (median over ``--reps``
runs after ``--warmup`` untimed ones), and ``predict()`` on one uint8 image (which adds the
uint8 -> normalised tensor conversion and the covariance), and prints ms/image, the parameter
count and the weights' size (float32 parameters + BatchNorm buffers). Design target: <= 5 ms
per image at the default 64 x 64 and < 5 MB of weights.

    python benchmarks/gravity_cnn_speed.py                      # mle head, 64 x 64
    python benchmarks/gravity_cnn_speed.py --head regression --image-size 224
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import numpy as np
import torch

from navzoo.estimators.attitude.gravity_net import GravityNet, predict


def _median_ms(fn, reps: int, warmup: int) -> float:
    for _ in range(warmup):
        fn()
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return 1e3 * statistics.median(ts)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--image-size", type=int, default=64)
    ap.add_argument("--head", choices=["mle", "regression"], default="mle")
    ap.add_argument("--width", type=int, default=32)
    ap.add_argument("--reps", type=int, default=300)
    ap.add_argument("--warmup", type=int, default=30)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)

    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    model = GravityNet(image_size=args.image_size, head=args.head, width=args.width).eval()
    x = torch.randn(1, 3, args.image_size, args.image_size)
    img = np.random.default_rng(0).integers(0, 256, (args.image_size, args.image_size, 3), dtype=np.uint8)

    with torch.no_grad():
        fwd = _median_ms(lambda: model(x), args.reps, args.warmup)
    pred = _median_ms(lambda: predict(model, img), args.reps, args.warmup)
    n_par = model.num_parameters()
    mb = model.weight_bytes() / 1e6
    print(f"gravity CNN ({args.head}, {args.image_size}x{args.image_size}, width {args.width}), "
          f"torch {torch.__version__}, {args.threads} thread(s), {platform.processor() or platform.machine()}")
    print(f"forward, batch 1:           {fwd:.3f} ms/image (median of {args.reps})")
    print(f"predict() one uint8 image:  {pred:.3f} ms/image")
    print(f"parameters:                 {n_par:,}")
    print(f"weights (float32 + BN):     {mb:.2f} MB")
    if args.image_size == 64 and args.threads == 1:
        ok = fwd <= 5.0 and mb < 5.0
        print(f"target (<= 5 ms, < 5 MB):   {'PASS' if ok else 'FAIL'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
