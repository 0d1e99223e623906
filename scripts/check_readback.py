#!/usr/bin/env python3
"""Reads every recording back with Rerun's own Python reader and checks it against what the
library computed (the CSVs of `kneesim record --export-csv DIR`): every logged scalar, exactly,
and no NaN or inf anywhere in any float column.

    python3 scripts/check_readback.py RECORDINGS_DIR CSV_DIR
"""

import csv
import math
import sys
from collections import defaultdict
from pathlib import Path

import pyarrow as pa
import rerun as rr


def floats(array):
    """All float values inside an arrow array, however nested."""
    t = array.type
    if pa.types.is_floating(t):
        return [v for v in array.to_pylist() if v is not None]
    if pa.types.is_list(t) or pa.types.is_large_list(t) or pa.types.is_fixed_size_list(t):
        return floats(array.flatten())
    if pa.types.is_struct(t):
        return [v for i in range(t.num_fields) for v in floats(array.field(i))]
    return []


def read(path):
    """(entity, index) -> value for every Scalars row; also checks every float is finite."""
    values = {}
    for chunk in rr.experimental.RrdReader(path).stream():
        batch = chunk.to_record_batch()
        names = batch.schema.names
        for i, name in enumerate(names):
            bad = [v for v in floats(batch.column(i)) if not math.isfinite(v)]
            if bad:
                sys.exit(f"{path}: {chunk.entity_path} {name} holds {bad[:3]}")
        if "Scalars:scalars" not in names or chunk.is_static:
            continue
        entity = chunk.entity_path.lstrip("/")
        col = batch.column(names.index("Scalars:scalars")).to_pylist()
        if "time" in names:
            idx = batch.column(names.index("time")).cast(pa.int64()).to_pylist()
            key = "time"
        else:
            idx = batch.column(names.index("eta_g_per_m")).to_pylist()
            key = "eta"
        for k, v in zip(idx, col):
            if v:
                values[(entity, key, k)] = v[0]
    return values


def main():
    rec_dir, csv_dir = Path(sys.argv[1]), Path(sys.argv[2])
    failures = 0
    for csv_path in sorted(csv_dir.glob("*.csv")):
        rrd = rec_dir / (csv_path.stem + ".rrd")
        stored = read(rrd)
        expected = {}
        for row in csv.DictReader(open(csv_path)):
            if row["time_s"]:
                key = (row["entity"], "time", round(float(row["time_s"]) * 1e9))
            else:
                key = (row["entity"], "eta", int(row["eta_g_per_m"]))
            expected[key] = float(row["value"])
        missing = [k for k in expected if k not in stored]
        extra = [k for k in stored if k not in expected]
        wrong = [(k, expected[k], stored[k]) for k in expected if k in stored and stored[k] != expected[k]]
        per_entity = defaultdict(int)
        for k in expected:
            per_entity[k[0]] += 1
        print(f"{rrd}: {len(expected)} scalars in {len(per_entity)} series; "
              f"{len(missing)} missing, {len(extra)} unexpected, {len(wrong)} different")
        for item in (missing[:3] + extra[:3] + wrong[:3]):
            print("   ", item)
        failures += len(missing) + len(extra) + len(wrong)
    if failures:
        sys.exit(f"{failures} mismatches")


if __name__ == "__main__":
    main()
