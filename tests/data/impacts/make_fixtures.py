"""Turns the impacts CSV of a 100 000-rocket `tolplan evaluate` run into a fixture of
tests/numerics/statistics_coverage.rs: NAME.bin, the (range_m, drift_m) of each sample in order as
little-endian f64 pairs, and NAME.json, what was flown.

    tolplan evaluate --mix MIX --samples 100000 --seed SEED [--design FILE] --csv NAME.csv
    python3 tests/data/impacts/make_fixtures.py NAME.csv NAME MIX SEED [DESIGN]

The test re-flies some of the samples and compares them bit for bit, so a fixture that the model
no longer flies fails loudly (re-make it with the same commands after a model change).
"""
import csv
import json
import struct
import sys

src, name, mix, seed = sys.argv[1:5]
design = sys.argv[5] if len(sys.argv) > 5 else None
pairs = []
with open(src) as f:
    for i, row in enumerate(csv.DictReader(f)):
        assert int(row["sample"]) == i
        pairs.append((float(row["range_m"]), float(row["drift_m"])))
with open(f"{name}.bin", "wb") as out:
    for r, d in pairs:
        out.write(struct.pack("<dd", r, d))
meta = {
    "mix": mix,
    "seed": int(seed),
    "samples": len(pairs),
    "design": design,
    "model_version": "tolplan-model-4",
    "command": f"tolplan evaluate --mix {mix} --samples {len(pairs)} --seed {seed}" + (f" --design {design}" if design else "") + f" --csv {name}.csv",
}
with open(f"{name}.json", "w") as out:
    json.dump(meta, out, indent=1)
    out.write("\n")
