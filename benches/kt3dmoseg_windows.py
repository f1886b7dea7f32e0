#!/usr/bin/env python3
"""Cut KT3DMoSeg into complete-trajectory windows for the complete-track methods of `multibody eval`.

For each clip: the window of consecutive frames (at least MIN_FRAMES) that maximises frames x tracks
seen in every frame of it; keep those tracks, drop the motions with fewer than MIN_TRACKS of them
(a projective factorisation needs 8 points for its fundamental matrices) and relabel the rest 1..n.
Clips left with fewer than 2 motions are skipped. Writes NAME.json files and an index.json that
`multibody eval OUT --method M` reads.

Usage: python3 benches/kt3dmoseg_windows.py ../shared/data/kt3dmoseg /tmp/kt3d_windows
"""
import json
import os
import sys

MIN_FRAMES = 5
MIN_TRACKS = 8


def best_window(visible):
    frames, points = len(visible), len(visible[0])
    best = None
    for start in range(frames):
        for end in range(start + MIN_FRAMES, frames + 1):
            kept = [p for p in range(points) if all(visible[f][p] for f in range(start, end))]
            score = (end - start) * len(kept)
            if best is None or score > best[0]:
                best = (score, start, end, kept)
    return best[1:]


def window(seq):
    visible = seq.get("visible") or [[x is not None for x in f] for f in seq["frames"]]
    start, end, kept = best_window(visible)
    counts = {}
    for p in kept:
        counts[seq["labels"][p]] = counts.get(seq["labels"][p], 0) + 1
    motions = sorted(l for l, c in counts.items() if l > 0 and c >= MIN_TRACKS)
    relabel = {l: i + 1 for i, l in enumerate(motions)}
    kept = [p for p in kept if seq["labels"][p] in relabel]
    return {
        "name": seq["name"],
        "source": seq["source"] + f" (frames {start}..{end - 1}, complete tracks only)",
        "motions": len(motions),
        "frames": [[seq["frames"][f][p] for p in kept] for f in range(start, end)],
        "labels": [relabel[seq["labels"][p]] for p in kept],
    }


def main(src, out):
    os.makedirs(out, exist_ok=True)
    index = json.load(open(os.path.join(src, "index.json")))
    entries = []
    for entry in index["sequences"]:
        cut = window(json.load(open(os.path.join(src, entry["name"] + ".json"))))
        if cut["motions"] < 2:
            print(f"{entry['name']}: fewer than 2 motions with {MIN_TRACKS} complete tracks, skipped")
            continue
        json.dump(cut, open(os.path.join(out, entry["name"] + ".json"), "w"))
        entries.append({"name": cut["name"], "motions": cut["motions"], "points": len(cut["labels"]),
                        "frames": len(cut["frames"]), "category": "kt3dmoseg"})
        print(f"{cut['name']}: {cut['motions']} motions, {len(cut['labels'])} tracks, {len(cut['frames'])} frames")
    json.dump({"dataset": "kt3dmoseg complete windows", "sequences": entries},
              open(os.path.join(out, "index.json"), "w"))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
