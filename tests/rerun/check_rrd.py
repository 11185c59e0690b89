"""Reads a peridigm rerun recording with the rerun-sdk Python package (0.36.x) and checks it.

Usage: check_rrd.py FILE.rrd --points N --frames F [--entity PATH]... [--same-as OTHER.rrd]

Independent of the Rust SDK that wrote the file: it uses rerun's own reader
(`rerun.experimental.RrdReader`). Checks that every given entity path is in the recording, that
`/points` has F rows on the timelines `step` and `time`, each with N positions and N colours, and
that the colours of the first and the last frame differ (damage grew). Prints one `key: value`
line per finding and `ok` at the end; exits 1 with the reason on the first failed check.

With --same-as: every entity of both recordings holds the same rows (static ones, and per `step`
the same values of every component), apart from rerun's own row ids, log times and recording
properties: a distributed run records what the serial run records.
"""
import argparse
import sys

import pyarrow as pa
import rerun as rr
from rerun.experimental import RrdReader


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


ap = argparse.ArgumentParser()
ap.add_argument("rrd")
ap.add_argument("--points", type=int, required=True)
ap.add_argument("--frames", type=int, required=True)
ap.add_argument("--entity", action="append", default=[])
ap.add_argument("--same-as")
args = ap.parse_args()


def content(path):
    """Entity path -> sorted rows (step or None, ((column, value), ...)) of a recording."""
    out = {}
    for c in RrdReader(path).stream().to_chunks():
        entity = str(c.entity_path)
        if entity.startswith("/__"):
            continue
        rb = c.to_record_batch()
        keep = [n for n in rb.schema.names if "RowId" not in n and "log_" not in n and n != "time"]
        columns = {n: rb.column(n).to_pylist() for n in keep}
        for k in range(rb.num_rows):
            row = tuple((n, repr(columns[n][k])) for n in keep if n != "step")
            out.setdefault(entity, []).append((columns["step"][k] if "step" in columns else -1, row))
    return {e: sorted(rows) for e, rows in out.items()}

print("rerun-sdk:", rr.__version__)
reader = RrdReader(args.rrd)
recordings = reader.recordings()
print("recordings:", [(r.application_id, r.recording_id) for r in recordings])
if len(recordings) != 1 or recordings[0].application_id != "peridigm":
    fail(f"expected one recording of application 'peridigm', found {recordings}")

chunks = reader.stream().to_chunks()
entities = sorted({str(c.entity_path) for c in chunks})
print("entities:", " ".join(entities))
for e in args.entity:
    if e not in entities:
        fail(f"entity {e} is missing")

# Rows of /points in time order, each (step, time, positions, colors).
rows = []
for c in chunks:
    if str(c.entity_path) != "/points" or c.is_static:
        continue
    for t in ("step", "time"):
        if t not in c.timeline_names:
            fail(f"/points chunk without the {t} timeline: {c.timeline_names}")
    rb = c.to_record_batch()
    names = rb.schema.names
    pos = [n for n in names if n.endswith("positions")]
    col = [n for n in names if n.endswith("colors")]
    if not pos or not col:
        fail(f"/points chunk without positions or colours: {names}")
    steps = rb.column("step").to_pylist()
    # Durations in nanoseconds (datetime.timedelta cannot hold them).
    times = rb.column("time").cast(pa.int64()).to_pylist()
    p = rb.column(pos[0]).to_pylist()
    k = rb.column(col[0]).to_pylist()
    rows.extend(zip(steps, times, p, k))
rows.sort(key=lambda r: r[0])
print("frames:", len(rows))
print("steps:", [r[0] for r in rows])
print("times [ns]:", [r[1] for r in rows])
if [r[1] for r in rows] != sorted(r[1] for r in rows):
    fail("the time timeline does not grow with the step timeline")
if len(rows) != args.frames:
    fail(f"expected {args.frames} frames of /points, found {len(rows)}")
counts = sorted({len(r[2]) for r in rows} | {len(r[3]) for r in rows})
print("points per frame:", counts)
if counts != [args.points]:
    fail(f"expected {args.points} positions and colours in every frame, found {counts}")
first, last = rows[0][3], rows[-1][3]
changed = sum(1 for a, b in zip(first, last) if a != b)
print("points whose colour changed:", changed)
if changed == 0:
    fail("the Damage colours of the first and the last frame are the same")
moved = max(abs(a[0] - b[0]) + abs(a[1] - b[1]) + abs(a[2] - b[2]) for a, b in zip(rows[0][2], rows[-1][2]))
print("largest position change:", moved)
if not moved > 0:
    fail("the points did not move")
if args.same_as:
    mine, theirs = content(args.rrd), content(args.same_as)
    if sorted(mine) != sorted(theirs):
        fail(f"entities differ: {sorted(set(mine) ^ set(theirs))}")
    for e in sorted(mine):
        if mine[e] != theirs[e]:
            fail(f"{e} differs from {args.same_as}")
    print("same as:", args.same_as, f"({len(mine)} entities)")
print("ok")
