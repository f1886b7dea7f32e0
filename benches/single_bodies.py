#!/usr/bin/env python3
"""Real single-motion sequences from a multi-motion data set: each of a sequence's two largest motions
(with at least 40 tracks) alone, as its own one-motion sequence (same frames, `visible` mask kept).
Measures how often n = 1 is found on real tracks (`multibody eval OUT --estimate-motions`).

    python3 benches/single_bodies.py SRC OUT [STEP]

SRC is a data folder with index.json (e.g. ../shared/data/kt3dmoseg); every STEP-th sequence is used
(default 1)."""
import collections
import json
import os
import sys

src, out = sys.argv[1], sys.argv[2]
step = int(sys.argv[3]) if len(sys.argv) > 3 else 1
os.makedirs(out, exist_ok=True)
index = json.load(open(f"{src}/index.json"))
sequences = []
for k, entry in enumerate(index["sequences"]):
    if k % step:
        continue
    seq = json.load(open(f"{src}/{entry['name']}.json"))
    counts = collections.Counter(label for label in seq["labels"] if label > 0)
    for label, count in counts.most_common(2):
        if count < 40:
            continue
        keep = [p for p, l in enumerate(seq["labels"]) if l == label]
        name = f"{entry['name']}_m{label}"
        body = {
            "name": name,
            "frames": [[frame[p] for p in keep] for frame in seq["frames"]],
            "labels": [1] * len(keep),
        }
        if seq.get("visible"):
            body["visible"] = [[v[p] for p in keep] for v in seq["visible"]]
        json.dump(body, open(f"{out}/{name}.json", "w"))
        sequences.append({"name": name, "category": entry.get("category", "all")})
json.dump({"sequences": sequences}, open(f"{out}/index.json", "w"))
print(f"{len(sequences)} single-motion sequences in {out}")
