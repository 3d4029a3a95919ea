#!/usr/bin/env python3
"""The alignment's speed figure: seconds of the alignment per 10k vertices of M', on 1 and 2 threads.

Runs BM_AlignTorus10k (bench_remesh: a generated torus, ~8.8k isotropic vertices, 50 iterations)
several times for each thread count, interleaved with an optional baseline binary, and prints the
best run per binary and thread count with its per-phase seconds. On a shared VM timings can double
within minutes: the script reads the steal time from /proc/stat around each run and takes the best
over the runs with less than 5% stolen when there are any. Slow phases without steal happen too
(the second vCPU busy elsewhere: two threads no faster than one), so compare against a baseline
binary run interleaved, and trust callgrind instruction counts for small changes
(docs/alignment.md, "How to measure").

  /usr/bin/python3 bench/align_speed.py [--bench build/bin/bench_remesh] [--baseline OTHER] [--runs 5]
      [--mesh FILE:TARGET_FACES ...] [--quadcage build/bin/quadcage] [--torus] [--no-post]

--mesh adds real meshes: `quadcage remesh FILE --target-faces N --threads T --report` (the default
pipeline: 50 alignment iterations; --no-post runs 70, see remesh_preset in remesh/pipeline.h),
timing the alignment stage of the report (its seconds, phases and M' vertex count); the torus
benchmark is then skipped unless --torus is given. --target-faces 13000 gives an M' of about 10k
vertices (9500 with --no-post), the paper's "most models are initially remeshed to 10,000
vertices" (Sec. 6).
"""
import argparse, json, os, re, subprocess, sys, tempfile


def cpu_times():
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    steal = v[7] if len(v) > 7 else 0
    return sum(v), steal


def run_once(exe, threads):
    t0, s0 = cpu_times()
    p = subprocess.run([exe, f"--benchmark_filter=BM_AlignTorus10k/{threads}/"], capture_output=True, text=True)
    t1, s1 = cpu_times()
    line = next((l for l in p.stdout.splitlines() if l.startswith("BM_AlignTorus10k")), None)
    if p.returncode != 0 or line is None:
        sys.exit(f"error: {exe}: benchmark failed: {p.stderr.strip()[:200]}")
    seconds = float(line.split()[1])
    counters = dict(re.findall(r"(\w+)=([0-9.]+k?)", line))
    vertices = float(counters["vertices"].rstrip("k")) * (1000 if counters["vertices"].endswith("k") else 1)
    steal = (s1 - s0) / max(1, t1 - t0)
    return {"seconds": seconds, "vertices": vertices, "steal": steal,
            "phases": {k[2:]: float(v) for k, v in counters.items() if k.startswith("s_")}}


def run_mesh(quadcage, mesh, threads, no_post):
    path, target = mesh.rsplit(":", 1)
    with tempfile.TemporaryDirectory() as d:
        rep, out = os.path.join(d, "r.json"), os.path.join(d, "o.obj")
        t0, s0 = cpu_times()
        p = subprocess.run([quadcage, "remesh", path, "-o", out, "--target-faces", target,
                            "--threads", str(threads), "--quiet", "--report", rep] + (["--no-post"] if no_post else []),
                           capture_output=True, text=True)
        t1, s1 = cpu_times()
        if p.returncode != 0:
            sys.exit(f"error: {quadcage} remesh {path}: {p.stderr.strip()[:200]}")
        with open(rep) as f:
            a = json.load(f)["alignment"]
    return {"seconds": a["seconds"], "vertices": a["vertices_before"],
            "steal": (s1 - s0) / max(1, t1 - t0), "phases": a["phase_seconds"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default="build/bin/bench_remesh")
    ap.add_argument("--baseline", help="another bench_remesh binary, run interleaved")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--mesh", action="append", default=[], metavar="FILE:TARGET_FACES")
    ap.add_argument("--quadcage", default="build/bin/quadcage")
    ap.add_argument("--torus", action="store_true", help="also the torus benchmark with --mesh")
    ap.add_argument("--no-post", action="store_true", help="run the --mesh remeshes with --no-post")
    a = ap.parse_args()
    for m in a.mesh:
        if ":" not in m or not m.rsplit(":", 1)[1].isdigit():
            ap.error(f"--mesh {m}: expected FILE:TARGET_FACES")
    jobs = []  # (label, function of thread count)
    if not a.mesh or a.torus:
        for e in [a.bench] + ([a.baseline] if a.baseline else []):
            jobs.append((e, lambda t, e=e: run_once(e, t)))
    for m in a.mesh:
        jobs.append((m, lambda t, m=m: run_mesh(a.quadcage, m, t, a.no_post)))
    results = {(label, t): [] for label, _ in jobs for t in (1, 2)}
    for r in range(a.runs):
        for label, job in jobs:
            for t in (1, 2):
                results[(label, t)].append(job(t))
    for (e, t), runs in results.items():
        quiet = [x for x in runs if x["steal"] <= 0.05]
        pool = quiet or runs
        best = min(pool, key=lambda x: x["seconds"])
        per10k = best["seconds"] * 10000 / best["vertices"]
        phases = ", ".join(f"{k} {v:.3f}" for k, v in sorted(best["phases"].items()))
        every = " ".join("%.2f" % x["seconds"] for x in runs)
        print(f"{e} threads {t}: best {best['seconds']:.3f} s = {per10k:.2f} s per 10k vertices "
              f"({len(quiet)}/{len(runs)} runs without steal; all: {every}) [{phases}]")


if __name__ == "__main__":
    main()
