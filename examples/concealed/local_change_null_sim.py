#!/usr/bin/env python3
"""Calibration of the local-change limit's noise null on pure thermocouple noise.

docs/diagnose.md, "A change no bed makes" (session 21). A recording of 200 samples of the
concealed benchmark's thermocouple noise (AR(1) phi 0.8, sd 1.0e-4 K, plus white 0.6e-4 K,
quantised to 0.4e-4 K) and no bed at all: its largest change of mean between two adjacent
stretches of w samples is compared with the largest over 10 pseudo-recordings of noise made
from the recording itself, as the diagnosis makes them for each member. With exchangeable
draws the recording is beyond all 10 with probability 1/11 = 0.09. Two ways to make the noise:

  block  blocks of 2w samples drawn from the residual, the stretches within 2w of the
         recording's largest change left out of the pool (session 19's plan)
  ar     an AR(3) by Yule-Walker on the residual, scaled so that the statistic's rms on the
         draw equals its rms over the residual's smallest 90 % of squares (/0.6232) — what
         attribution.cpp does since session 21

Prints, per way and width, the fraction of recordings beyond factor 1 and 1.5 and the
largest ratio; with `step` also for a step of 8 noise sd at a random time (detection).
Usage: local_change_null_sim.py [reps]   (pure Python, a few seconds for 150 reps)
"""
import math
import random
import sys

N, PHI, SD_AR, SD_WHITE, QUANTUM = 200, 0.8, 1e-4, 0.6e-4, 0.4e-4
REPS = int(sys.argv[1]) if len(sys.argv) > 1 else 150
rng = random.Random(20261223)


def noise():
    y, x = [], rng.gauss(0, SD_AR)
    for _ in range(N):
        x = PHI * x + rng.gauss(0, SD_AR * math.sqrt(1 - PHI * PHI))
        y.append(round((x + rng.gauss(0, SD_WHITE)) / QUANTUM) * QUANTUM)
    return y


def changes(x, w):
    c = [0.0]
    for v in x:
        c.append(c[-1] + v)
    return [((c[t + w] - c[t]) - (c[t] - c[t - w])) / w for t in range(w, len(x) - w + 1)]


def trimmed_rms(d):
    sq = sorted(v * v for v in d)
    keep = max(1, 9 * len(sq) // 10)
    return math.sqrt(sum(sq[:keep]) / keep / 0.6232)


def levinson(r, p):
    a, e = [], r[0]
    for k in range(1, p + 1):
        kk = (r[k] - sum(a[j] * r[k - 1 - j] for j in range(len(a)))) / e if e > 0 else 0.0
        a = [a[j] - kk * a[k - 2 - j] for j in range(len(a))] + [kk]
        e *= 1 - kk * kk
    return a


def ar_draw(a):
    h, y = [0.0] * len(a), []
    for t in range(200 + N):
        v = rng.gauss(0, 1) + sum(a[j] * h[j] for j in range(len(a)))
        h = [v] + h[:-1]
        if t >= 200:
            y.append(v)
    return y


def null_block(e, w, at):
    meet = at + w
    lo, hi, block = max(meet - 2 * w, 0), min(N, meet + 2 * w), 2 * w
    starts = [s for s in range(N - block + 1) if s + block <= lo or s >= hi]
    top = 0.0
    for _ in range(10):
        x = []
        while len(x) < N:
            s = rng.choice(starts)
            x.extend(e[s:s + block])
        top = max(top, max(abs(v) for v in changes(x[:N], w)))
    return top


def null_ar(e, w, at):
    mu = sum(e) / N
    x = [v - mu for v in e]
    a = levinson([sum(x[i] * x[i + k] for i in range(N - k)) / N for k in range(4)], 3)
    target, top = trimmed_rms(changes(e, w)), 0.0
    for _ in range(10):
        c = changes(ar_draw(a), w)
        scale = target / math.sqrt(sum(v * v for v in c) / len(c))
        top = max(top, scale * max(abs(v) for v in c))
    return top


for step in (0.0, 8.0):
    for name, null in (("block", null_block), ("ar", null_ar)):
        for w in (5, 10, 20):
            r = []
            for _ in range(REPS):
                e = noise()
                if step:
                    t0 = rng.randrange(40, 160)
                    e = [v + (step * 1.17e-4 if i >= t0 else 0.0) for i, v in enumerate(e)]
                d = changes(e, w)
                at = max(range(len(d)), key=lambda i: abs(d[i]))
                r.append(abs(d[at]) / null(e, w, at))
            print("%-5s w=%2d step=%3.0f sd: beyond x1 %.3f  beyond x1.5 %.3f  largest ratio %.2f"
                  % (name, w, step, sum(v > 1 for v in r) / REPS, sum(v > 1.5 for v in r) / REPS,
                     max(r)))
