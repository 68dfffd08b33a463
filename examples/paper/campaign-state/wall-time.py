#!/usr/bin/env python3
"""The reference campaign's wall time on the idle 2-core machine, from its own records.

The campaign ran over several sessions, paused (kill -STOP) beside builds, once beside CI at
nice 19, and was killed at session ends and resumed from its last checkpoint. Its progress
lines were time-stamped (progress-stamped.log: one line per 2 s of simulated time) and every
pause, resume, renice, kill and binary switch was logged (HISTORY). This script:

1. splits the run into the segments between consecutive progress stamps;
2. calls a segment clean when no HISTORY event and no note falls inside it and it overlaps no
   disturbed period (from a `pause` or `renice 19` line to the next `continue`, `renice 0`,
   `resume` or `start` line: a campaign paused or starved beside CI for several segments), so
   that the machine was then running the campaign alone, at normal priority; a clean segment
   keeps its stamped duration;
3. gives every other segment the pace (wall seconds per simulated second) interpolated in t
   between the nearest clean segments before and after it;
4. prints the segments and the total: measured (clean) plus interpolated, and the part up to
   t = 80 s (the drilling; the dwell and lift follow).

Usage: wall-time.py HISTORY progress-stamped.log [START]
START: when the campaign started (ISO 8601, UTC); by default 2026-12-17T13:58:00Z, the first
HISTORY line's 13:58 (minute precision).
"""
import datetime as dt
import re
import sys

STAMP = re.compile(r"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")
T_OF = re.compile(r"t = ([0-9.]+)")


def when(s):
    return dt.datetime.strptime(s, "%Y-%m-%dT%H:%M:%SZ").replace(tzinfo=dt.timezone.utc)


OPENS = re.compile(r"^(pause|renice 19|resume at nice 19)\b")
CLOSES = re.compile(r"^(continue|renice 0|resume|start)\b")


def main(history, stamped, start):
    events, periods, opened = [], [], None
    for line in open(history):
        stamps = [when(m.group(1)) for m in STAMP.finditer(line)]
        events += stamps
        if not stamps:
            continue
        head = line.strip()
        if opened is not None and CLOSES.match(head) and not OPENS.match(head):
            periods.append((opened, stamps[0]))
            opened = None
        if OPENS.match(head) and opened is None:
            opened = stamps[0]
    if opened is not None:
        periods.append((opened, dt.datetime.max.replace(tzinfo=dt.timezone.utc)))
    points = [(when(start), 0.0, "")]
    for line in open(stamped):
        m, t = STAMP.match(line), T_OF.search(line)
        if not (m and t):
            continue  # "starting" / "continues from" lines: the resume is in HISTORY too
        note = line[line.index(t.group(0)) + len(t.group(0)):].strip()
        note = "" if note.startswith("s of") else note
        points.append((when(m.group(1)), float(t.group(1)), note))
    segments = []
    for (w0, t0, _), (w1, t1, note) in zip(points, points[1:]):
        disturbed = (bool(note) or any(w0 < e <= w1 for e in events) or
                     any(a < w1 and w0 < b for a, b in periods))
        segments.append({"t0": t0, "t1": t1, "wall": (w1 - w0).total_seconds(),
                         "clean": not disturbed, "note": note})
    clean = [s for s in segments if s["clean"]]
    if not clean:
        sys.exit("wall-time.py: no clean segment to take a pace from")

    def pace_at(t):
        # Wall s per simulated s at t: linear between the clean segments' midpoints.
        mids = [(0.5 * (s["t0"] + s["t1"]), s["wall"] / (s["t1"] - s["t0"])) for s in clean]
        before = [m for m in mids if m[0] <= t]
        after = [m for m in mids if m[0] >= t]
        if not before:
            return after[0][1]
        if not after:
            return before[-1][1]
        (ta, pa), (tb, pb) = before[-1], after[0]
        return pa if tb == ta else pa + (pb - pa) * (t - ta) / (tb - ta)

    total = measured = to_80 = 0.0
    print("t from   to      stamped min   used min   how")
    for s in segments:
        if s["clean"]:
            used, how = s["wall"], "measured"
            measured += used
        else:
            used = pace_at(0.5 * (s["t0"] + s["t1"])) * (s["t1"] - s["t0"])
            how = "interpolated (pause, kill, renice or switch inside" + \
                (": " + s["note"] if s["note"] else "") + ")"
        total += used
        if s["t1"] <= 80.0 + 1e-3:
            to_80 += used  # the drilling to the final depth (PHYSICS.md: 80 s), dwell and lift after
        print(f"{s['t0']:6.1f} {s['t1']:6.1f}   {s['wall'] / 60:9.1f}   {used / 60:8.1f}   {how}")
    t_end = segments[-1]["t1"]
    print(f"simulated {t_end:.1f} s; measured segments {measured / 3600:.2f} h "
          f"({sum(s['t1'] - s['t0'] for s in clean):.0f} s of simulated time), "
          f"idle-machine wall time {total / 3600:.2f} h ({to_80 / 3600:.2f} h to t = 80 s)")


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit("usage: wall-time.py HISTORY progress-stamped.log [START]")
    main(sys.argv[1], sys.argv[2], sys.argv[3] if len(sys.argv) == 4 else "2026-12-17T13:58:00Z")
