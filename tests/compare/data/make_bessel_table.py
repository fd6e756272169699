#!/usr/bin/env python3
"""Writes bessel_j01_mpmath.csv: J0(x) and J1(x) by mpmath at 40 digits, the
oracle of tests/compare/bessel_test.cpp.

    /usr/bin/python3 tests/compare/data/make_bessel_table.py > tests/compare/data/bessel_j01_mpmath.csv

x is written with repr() so that the test reads back the very double that
was evaluated; the values carry 22 significant digits (a double needs 17).
"""
import random

import mpmath

mpmath.mp.dps = 40


def arguments():
    xs = [0.0, 1e-300, 1e-10, 1e-5]
    xs += [0.05 * k for k in range(1, 601)]            # (0, 30]: the recurrence range and its edge
    rng = random.Random(20261217)
    xs += sorted(rng.uniform(30.0, 400.0) for _ in range(300))   # the asymptotic range
    xs += sorted(10 ** rng.uniform(2.6, 3.7) for _ in range(100))  # to ~5000, the Hankel integrals' far tail
    return xs


print("# x, J0(x), J1(x): mpmath", mpmath.__version__, "at 40 digits (make_bessel_table.py)")
for x in arguments():
    X = mpmath.mpf(x)
    print(f"{x!r},{mpmath.nstr(mpmath.besselj(0, X), 22)},{mpmath.nstr(mpmath.besselj(1, X), 22)}")
