#!/usr/bin/python3
"""Fits the polynomial of the noise's single-precision log (pic/normal.h, log_positive).

log x = n ln2 + log1p(r) with x = 2^n (1 + r), 1 + r in [2/3, 4/3); log1p(r) = r + r^2 P(r)
with P of degree 7. P minimizes the largest relative error of r + r^2 P(r) against log1p(r) on
that interval (Lawson's iteratively reweighted least squares on Chebyshev nodes). The
coefficients are rounded to float one at a time, lowest first, the higher ones refitted after
each rounding. Prints them as C++ hex float literals, P's constant term first.

  scripts/fit_log_polynomial.py
"""
import argparse

import numpy as np

DEGREE = 7
NODES = 4000
LAWSON_STEPS = 300


def main():
    argparse.ArgumentParser(description=__doc__.split("\n")[0]).parse_args()
    lo, hi = 2.0 / 3.0 - 1.0, 4.0 / 3.0 - 1.0
    r = np.cos(np.pi * (np.arange(NODES) + 0.5) / NODES) * (hi - lo) / 2 + (hi + lo) / 2
    # (log1p(r) - r) / r^2 in double: the smallest node is ~1e-4, where the cancellation costs
    # ~1e-12 of relative precision, far below float's 6e-8.
    g = (np.log1p(r) - r) / r**2
    weight = r**2 / np.abs(np.log1p(r))  # error of r^2 P relative to log1p(r)
    powers = np.vander(r, DEGREE + 1, increasing=True)
    fixed = []
    for k in range(DEGREE + 1):
        target = g - powers[:, :k] @ np.array(fixed) if k else g
        basis = powers[:, k:]
        lawson = np.full(NODES, 1.0 / NODES)
        for _ in range(LAWSON_STEPS):
            root = np.sqrt(lawson) * weight
            coef, *_ = np.linalg.lstsq(basis * root[:, None], target * root, rcond=None)
            error = np.abs(weight * (basis @ coef - target))
            lawson = lawson * error
            lawson /= lawson.sum()
        fixed.append(float(np.float32(coef[0])))
    rounded = np.abs(weight * (powers @ np.array(fixed) - g)).max()
    print(f"largest relative error of the rounded fit on the nodes (before float evaluation): {rounded:.3e}")
    print(", ".join(literal(c) for c in fixed))


def literal(c):
    """c as a C++ hex float literal without trailing zeros, e.g. -0x1.00145p-2f."""
    mantissa, exponent = c.hex().split("p")
    return f"{mantissa.rstrip('0').rstrip('.')}p{exponent}f"


if __name__ == "__main__":
    main()
