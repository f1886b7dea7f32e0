#!/usr/bin/env python3
"""Hash every answer of a `multibody` binary on the data sets, to show that a change kept outputs identical.

    python3 benches/answers.py BIN [--data ../shared/data] [--out DIR] [--jobs 2]
    python3 benches/answers.py --compare DIR_A DIR_B   # two binaries' kept answers, file by file

Writes the requests once (into DIR/requests, reused by later runs): for Hopkins155, KT3DMoSeg and
Hopkins12 the multi-frame request of each sequence with n given and without it; every fifth Hopkins155
sequence with each multi-frame method; the two-view request of each Hopkins155 and KT3DMoSeg sequence's
first and last frames (as `multibody eval DIR --two-view --write-pairs` cuts them) with n given, without
it, and with 50 % of the matches re-paired (`--repair 0.5`); each adelaide_static pair with n given and
without. Then runs BIN on each (`multibody two-view|multi-frame FILE`), removes `timings_ms` from the
response (or keeps the error body), and prints one SHA-256 per set and one over all sets. The per-request
answers are kept in DIR/answers/BIN_HASH/ so that two binaries can be compared file by file with diff.
"""

import argparse
import concurrent.futures as cf
import hashlib
import json
import os
import subprocess
import sys

METHODS = ["gpca", "lsa", "depthinit-gpca", "depthinit-lsa", "seginit-gpca", "seginit-lsa",
           "pairwise", "siminit-lsa", "fused-lsa"]


def add(sets, out, name, sequence, request):
    """Set `name` gets `sequence`'s request, written once to OUT/name/sequence.json (whole or not at
    all: written aside, then renamed, so that two runs sharing OUT never read half a file)."""
    path = os.path.join(out, name, sequence + ".json")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if not os.path.exists(path):
        aside = f"{path}.{os.getpid()}"
        with open(aside, "w") as f:
            json.dump(request, f, separators=(",", ":"))
        os.replace(aside, path)
    sets.setdefault(name, []).append((sequence, path))


def multi_frame_sets(data, out):
    """Multi-frame requests per set name: {set: [(name, path)]}."""
    sets = {}
    for dataset in ["hopkins155", "kt3dmoseg", "hopkins12"]:
        index = json.load(open(os.path.join(data, dataset, "index.json")))
        for k, entry in enumerate(index["sequences"]):
            seq = json.load(open(os.path.join(data, dataset, entry["name"] + ".json")))
            base = {"frames": seq["frames"]}
            if "image_size" in seq:
                base["image_size"] = seq["image_size"]
            cases = [("mf-given", dict(base, motions=seq["motions"])), ("mf-estimated", base)]
            if dataset == "hopkins155" and k % 5 == 0:
                cases += [(f"mf-{m}", dict(base, motions=seq["motions"], method=m))
                          for m in METHODS if m != "fused-lsa"]
            for case, request in cases:
                add(sets, out, f"{dataset}-{case}", entry["name"], request)
    return sets


def two_view_sets(bin_, data, out):
    """Two-view requests per set name, from the pairs `eval --write-pairs` cuts."""
    sets = {}
    for dataset, repairs in [("hopkins155", [0.0, 0.5]), ("kt3dmoseg", [0.0]), ("adelaide_static", [0.0])]:
        for repair in repairs:
            pairs = os.path.join(out, f"pairs-{dataset}-{repair}")
            if not os.path.exists(os.path.join(pairs, "index.json")):
                subprocess.run([bin_, "eval", os.path.join(data, dataset), "--two-view", "--repair",
                                str(repair), "--write-pairs", pairs], check=True, capture_output=True)
            index = json.load(open(os.path.join(pairs, "index.json")))
            for entry in index["sequences"]:
                pair = json.load(open(os.path.join(pairs, entry["name"] + ".json")))
                base = {"x1": pair["x1"], "x2": pair["x2"]}
                cases = [("tv-given", dict(base, motions=pair["motions"]))]
                if repair == 0.0:
                    cases.append(("tv-estimated", base))
                for case, request in cases:
                    name = f"{dataset}-{case}" + (f"-repair{repair}" if repair else "")
                    add(sets, out, name, entry["name"], request)
    return sets


def answer(bin_, kind, path):
    """The response without timings (or the error body), as canonical JSON bytes."""
    run = subprocess.run([bin_, kind, path], capture_output=True)
    try:
        body = json.loads(run.stdout)
    except ValueError:
        body = {"stdout": run.stdout.decode(errors="replace"), "status": run.returncode,
                "stderr": run.stderr.decode(errors="replace")}
    if isinstance(body, dict):
        body.pop("timings_ms", None)
    return json.dumps(body, sort_keys=True, separators=(",", ":")).encode()


def compare(a, b):
    """Compare two folders of kept answers file by file; an error answer counts by its exit status."""
    def norm(text):
        body = json.loads(text)
        if isinstance(body, dict) and ("unparsed_stdout" in body or "stderr" in body):
            return ("error", body.get("status"))
        return text
    total = differ = 0
    for name in sorted(os.listdir(b)):
        files = sorted(os.listdir(os.path.join(b, name)))
        bad = [f for f in files if not os.path.exists(os.path.join(a, name, f))
               or norm(open(os.path.join(a, name, f)).read()) != norm(open(os.path.join(b, name, f)).read())]
        total, differ = total + len(files), differ + len(bad)
        print(f"{name}: {len(files) - len(bad)} of {len(files)} equal" + (f" (differ: {bad[:5]})" if bad else ""))
    print(f"{total - differ} of {total} answers equal")
    return 1 if differ else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bin", nargs="?")
    ap.add_argument("--compare", nargs=2, metavar=("DIR_A", "DIR_B"))
    ap.add_argument("--data", default="../shared/data")
    ap.add_argument("--out", default="/tmp/multibody-answers")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", default="", help="only sets whose name contains one of these (comma separated)")
    args = ap.parse_args()
    if args.compare:
        return compare(*args.compare)
    bin_ = os.path.abspath(args.bin)
    requests = os.path.join(args.out, "requests")
    os.makedirs(requests, exist_ok=True)
    sets = {}
    sets.update({k: ("two-view", v) for k, v in two_view_sets(bin_, args.data, requests).items()})
    sets.update({k: ("multi-frame", v) for k, v in multi_frame_sets(args.data, requests).items()})
    with open(bin_, "rb") as f:
        bin_hash = hashlib.sha256(f.read()).hexdigest()[:12]
    kept = os.path.join(args.out, "answers", bin_hash)
    total = hashlib.sha256()
    with cf.ThreadPoolExecutor(args.jobs) as pool:
        for name in sorted(sets):
            if not any(o in name for o in args.only.split(",")):
                continue
            kind, items = sets[name]
            answers = list(pool.map(lambda item: answer(bin_, kind, item[1]), items))
            digest = hashlib.sha256()
            os.makedirs(os.path.join(kept, name), exist_ok=True)
            for (seq, _), body in zip(items, answers):
                digest.update(seq.encode() + b"\n" + body + b"\n")
                with open(os.path.join(kept, name, seq + ".json"), "wb") as f:
                    f.write(body)
            total.update(name.encode() + b" " + digest.hexdigest().encode() + b"\n")
            print(f"{digest.hexdigest()[:16]}  {name} ({len(items)} answers)", flush=True)
    print(f"{total.hexdigest()[:16]}  all (answers kept in {kept})")


if __name__ == "__main__":
    sys.exit(main())
