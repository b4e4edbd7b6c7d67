#!/usr/bin/env python3
"""i0_reference.py: reference values of the scaled Bessel function e^-z I0(z) for the tests of
`haff asymptotics` (tests/haff/test_asymptotics.c), computed with mpmath at 40 digits,
independently of GSL.

    python3 data/haff/i0_reference.py > data/haff/i0_reference.csv

z runs over 21 points, 10^(-3 + 0.3 k), k = 0..20 (1e-3 to 1e3): the double nearest to each is
written with repr() (which reads back to the same double) and I0 is evaluated at that double's
exact binary value, so the reference needs no rounding of z. The values are printed to 25
significant digits.
"""
import sys

import mpmath

DIGITS = 40


def main():
    mpmath.mp.dps = DIGITS
    out = sys.stdout
    out.write("# e^-z I0(z) from mpmath %s: mpmath.besseli(0, z) * mpmath.exp(-z) at mp.dps = %d\n"
              % (mpmath.__version__, DIGITS))
    out.write("# command: python3 data/haff/i0_reference.py > data/haff/i0_reference.csv\n")
    out.write("# z: a double (repr, exact binary value used); i0_scaled: 25 significant digits\n")
    out.write("z,i0_scaled\n")
    for k in range(21):
        z = float(mpmath.mpf(10) ** (mpmath.mpf(-3) + mpmath.mpf(3) * k / 10))
        zm = mpmath.mpf(z)  # exact binary value of the double
        v = mpmath.besseli(0, zm) * mpmath.exp(-zm)
        out.write("%r,%s\n" % (z, mpmath.nstr(v, 25, min_fixed=1, max_fixed=0)))


if __name__ == "__main__":
    main()
