#!/usr/bin/env python3
"""Checks that two recordings hold the same data, read back with Rerun's own Python reader:
typically a sweep merged from shards (`rerun rrd merge`) against the same sweep run unsharded.

    python3 scripts/compare_recordings.py [--ignore-shard-note] MERGED.rrd WHOLE.rrd

Compares, value for value (floats exactly):
- every temporal row of every component, keyed by (entity, component, timeline -> index) over
  all of the row's timelines: the Scalars of the per-run summaries on `run` and of the per-run
  curves on `time` / `theta_mdeg`, and whatever else is logged over time;
- every static component (the `parameters` TextDocument, series names and colours, ...), as the
  viewer sees it: the last value logged wins;
- the recording stores (application and recording id) and the number of blueprint stores.
Row ids and chunk boundaries are ignored: they differ between a merged and an unsharded file.
With --ignore-shard-note the "; this file: shard I of N)" note in the first line of the
`parameters` text may differ (a merged sweep keeps shard 1's "shard 1 of N", the unsharded one
says "shard 1 of 1"); the rest of that text must still be identical, and the notes are printed.
Prints the counts compared; exits 1 on any difference, any duplicated temporal row or when the
files hold no Scalars at all.
"""

import math
import re
import sys
from collections import Counter, defaultdict

import pyarrow as pa
import rerun as rr


def canonical(value):
    """A hashable, exactly comparable form of an arrow value (floats by their bits, NaN = NaN)."""
    if isinstance(value, float):
        return ("nan",) if math.isnan(value) else value.hex()
    if isinstance(value, (list, tuple)):
        return tuple(canonical(v) for v in value)
    if isinstance(value, dict):
        return tuple(sorted((k, canonical(v)) for k, v in value.items()))
    return value


HEX_FLOAT = re.compile(r"-?0x[0-9a-f.]+p[-+]\d+$")


def readable(value):
    """canonical() undone for printing: floats back from their hex form."""
    if isinstance(value, (list, tuple)):
        return type(value)(readable(v) for v in value)
    if isinstance(value, str) and HEX_FLOAT.match(value):
        return float.fromhex(value)
    return value


def is_control(field):
    """The row-id column (and any other control column) of a chunk's record batch."""
    meta = field.metadata or {}
    kind = meta.get(b"rerun:kind") or meta.get(b"rerun.kind") or b""
    return kind == b"control" or "RowId" in field.name or field.name.startswith("rerun.controls")


def read(path):
    reader = rr.experimental.RrdReader(path)
    stores = sorted((s.application_id, s.recording_id) for s in reader.recordings())
    blueprints = len(reader.blueprints())
    temporal = defaultdict(list)  # (entity, component, ((timeline, index), ...)) -> [value, ...]
    static = {}  # (entity, component) -> value
    chunks = 0
    for chunk in reader.stream():
        chunks += 1
        batch = chunk.to_record_batch()
        entity = chunk.entity_path
        timelines = sorted(chunk.timeline_names)
        indices = {}
        for t in timelines:
            col = batch.column(batch.schema.names.index(t))
            if pa.types.is_temporal(col.type):
                col = col.cast(pa.int64())
            indices[t] = col.to_pylist()
        for i, field in enumerate(batch.schema):
            if field.name in indices or is_control(field):
                continue
            values = batch.column(i).to_pylist()
            for row, value in enumerate(values):
                if value is None:
                    continue
                if chunk.is_static:
                    static[(entity, field.name)] = canonical(value)
                else:
                    index = tuple((t, indices[t][row]) for t in timelines)
                    temporal[(entity, field.name, index)].append(canonical(value))
    return {
        "stores": stores,
        "blueprints": blueprints,
        "chunks": chunks,
        "temporal": temporal,
        "static": static,
    }


def describe(name, r):
    comps = Counter(k[1] for k in r["temporal"])
    entities = {k[0] for k in r["temporal"]}
    timelines = Counter(t for k in r["temporal"] for t, _ in k[2])
    scalars = comps.get("Scalars:scalars", 0)
    print(
        f"{name}: {r['chunks']} chunks, stores {r['stores']}, {r['blueprints']} blueprint(s); "
        f"{sum(comps.values())} temporal values in {len(entities)} entities "
        f"({scalars} Scalars; per timeline: {dict(sorted(timelines.items()))}); "
        f"{len(r['static'])} static components in {len({k[0] for k in r['static']})} entities"
    )


def diff(kind, a, b):
    """Keys only in a, only in b, and with different values."""
    only_a = [k for k in a if k not in b]
    only_b = [k for k in b if k not in a]
    different = [k for k in a if k in b and a[k] != b[k]]
    return [(kind, "only in the first", k) for k in only_a] + \
        [(kind, "only in the second", k) for k in only_b] + \
        [(kind, "different", k, readable(a[k]), readable(b[k])) for k in different]


PARAMETERS = ("/parameters", "TextDocument:text")
SHARD_NOTE = re.compile(r"; this file: shard \d+ of \d+\)")


def strip_shard_note(r):
    """Removes the shard note from the parameters text; returns the note."""
    value = r["static"].get(PARAMETERS)
    if not value or not isinstance(value[0], str):
        return None
    first_line = value[0].split("\n", 1)[0]
    notes = SHARD_NOTE.findall(first_line)
    if len(notes) != 1:
        return None
    r["static"][PARAMETERS] = (SHARD_NOTE.sub(")", value[0], count=1),) + tuple(value[1:])
    return notes[0]


def main():
    args = sys.argv[1:]
    ignore_shard_note = "--ignore-shard-note" in args
    args = [a for a in args if a != "--ignore-shard-note"]
    if len(args) != 2:
        sys.exit(__doc__)
    first, second = args
    a, b = read(first), read(second)
    if ignore_shard_note:
        notes = strip_shard_note(a), strip_shard_note(b)
        print(f"parameters: shard notes {notes[0]!r} and {notes[1]!r} left out of the comparison")
    describe(first, a)
    describe(second, b)
    problems = []
    if a["stores"] != b["stores"]:
        problems.append(("stores", a["stores"], b["stores"]))
    if a["blueprints"] != b["blueprints"]:
        problems.append(("blueprint stores", a["blueprints"], b["blueprints"]))
    for name, r in (("first", a), ("second", b)):
        dups = [k for k, v in r["temporal"].items() if len(v) > 1]
        if dups:
            problems.append((f"rows logged more than once in the {name}", len(dups), dups[:3]))
    # Duplicates aside (reported above), compare as multisets.
    ta = {k: sorted(v) for k, v in a["temporal"].items()}
    tb = {k: sorted(v) for k, v in b["temporal"].items()}
    problems += diff("temporal", ta, tb)
    problems += diff("static", a["static"], b["static"])

    scalars = sum(1 for k in ta if k[1] == "Scalars:scalars")
    runs = {k[2] for k in ta if k[0].startswith("/sweep/summary/")}
    curves = {k[0] for k in ta if k[0].startswith("/sweep/runs/")}
    params = a["static"].get(PARAMETERS)
    print(f"compared {len(ta)} temporal rows ({scalars} Scalars, {len(runs)} run indices of the "
          f"summaries, {len(curves)} per-run curve series) and {len(a['static'])} static components"
          f" (parameters: {len(params[0]) if params else 'MISSING'} characters)")
    if not scalars:
        problems.append(("no Scalars", first))
    if params is None:
        problems.append(("no static parameters TextDocument", first))
    if problems:
        kinds = Counter(p[:2] if p[0] in ("temporal", "static") else p[:1] for p in problems)
        print(f"DIFFERENT: {len(problems)} differences between {first} and {second}:",
              file=sys.stderr)
        for kind, count in kinds.items():
            examples = [p for p in problems if p[:len(kind)] == kind][:5]
            print(f"  {' '.join(map(str, kind))}: {count}, e.g.", file=sys.stderr)
            for p in examples:
                print("     ", *p[len(kind):], file=sys.stderr)
        sys.exit(1)
    print("same values")


if __name__ == "__main__":
    main()
