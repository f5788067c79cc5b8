#!/usr/bin/env python3
"""Bit flips in one part of a small sweep: each flip in a fresh copy of the results directory,
then `summarize` (and `sweep --resume`); tallied as refused (exit 2), failed (exit 1), accepted with
the part's rows unchanged, accepted with rows changed. Usage: flips.py BINARY WORKDIR N (needs pyarrow)"""
import os, random, shutil, subprocess, sys, glob, collections
import pyarrow.parquet as pq
B, W, N = sys.argv[1], sys.argv[2], int(sys.argv[3])
SMOKE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "sweeps", "smoke.toml")
os.makedirs(W, exist_ok=True)
base = os.path.join(W, "base")
if not os.path.exists(base):
    subprocess.run([B, "sweep", SMOKE, "--out", base, "--backend", "cpu"], check=True, capture_output=True)
parts = sorted(p for p in glob.glob(os.path.join(base, "**", "*.parquet"), recursive=True))
part = parts[1]
rel = os.path.relpath(part, base)
orig = pq.read_table(part)
size = os.path.getsize(part)
rng = random.Random(7)
tally = {c: collections.Counter() for c in ("summarize", "resume")}
for i in range(N):
    bit = rng.randrange(size * 8)
    for cmd in ("summarize", "resume"):
        d = os.path.join(W, "flip")
        shutil.rmtree(d, ignore_errors=True)
        shutil.copytree(base, d)
        p = os.path.join(d, rel)
        with open(p, "r+b") as f:
            f.seek(bit // 8); b = f.read(1)[0]; f.seek(bit // 8); f.write(bytes([b ^ (1 << (bit % 8))]))
        args = [B, "summarize", d] if cmd == "summarize" else [B, "sweep", SMOKE, "--out", d, "--resume", "--backend", "cpu"]
        r = subprocess.run(args, capture_output=True, text=True, timeout=300)
        if r.returncode == 0:
            try:
                t = pq.read_table(p)
                same = t.equals(orig)
            except Exception:
                same = False
            tally[cmd]["accepted, rows unchanged" if same else "accepted, rows changed or unreadable"] += 1
        else:
            tally[cmd][{2: "refused (2)", 1: "failed (1)"}.get(r.returncode, f"exit {r.returncode}")] += 1
for cmd, c in tally.items():
    print(cmd, dict(c))
