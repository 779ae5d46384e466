#!/usr/bin/env python3
"""The table of benchmarks/sincos_experiment.rs (an experiment, not part of
tsfuzzy; see docs/performance.md, "A sin and cos of our own").

Row k (k = 0..255) holds, for a = k/64 and exactly (rational Taylor sums,
then rounded once): sin a and cos a each split into a head of 27
significant bits and a double tail, the doubles nearest sin a and cos a,
and the error allowances 2^-62 |sin a| and 2^-62 |cos a| (infinite where
the experiment's Fast2Sum could not apply). Rows past k = 204 are never
reached (|x| < 204/64 is the covered range). Writes the Rust array to
standard output:

    python3 benchmarks/sincos_table.py > benchmarks/sincos_table.inc
"""
from fractions import Fraction as F
import math
import struct

K = 204


def sin_cos(a):
    s, c, term, n = F(0), F(0), F(1), 0
    while n < 90:
        r = n % 4
        if r == 0:
            c += term
        elif r == 1:
            s += term
        elif r == 2:
            c -= term
        else:
            s -= term
        n += 1
        term = term * a / n
    assert abs(term) < F(1, 10**70)
    return s, c


def head(v, bits=27):
    if v == 0:
        return F(0)
    e = math.floor(math.log2(abs(float(v))))
    while abs(v) >= F(2) ** (e + 1):
        e += 1
    while abs(v) < F(2) ** e:
        e -= 1
    scale = F(2) ** (bits - 1 - e)
    return F(round(v * scale)) / scale


def bits(v):
    return "0x%016x" % struct.unpack("<Q", struct.pack("<d", v))[0]


E = 2.0 ** -62
print("[")
for k in range(256):
    if k > K:
        row = [0.0] * 6 + [math.inf, math.inf]
    else:
        s, c = sin_cos(F(k, 64))
        s1, c1 = head(s), head(c)
        row = [float(s1), float(s - s1), float(c1), float(c - c1), float(s), float(c)]
        # Fast2Sum(s1, c1 t1) needs |s1| >= |c1 t1| (|t1| <= 1/128) or s1 = 0;
        # Fast2Sum(c1, -s1 t1) likewise
        es = E * abs(float(s)) if s1 == 0 or abs(s1) >= abs(c1) / 128 else math.inf
        ec = E * abs(float(c)) if abs(c1) >= abs(s1) / 128 else math.inf
        row += [es, ec]
    print("    [" + ", ".join(bits(v) for v in row) + "],")
print("]")
