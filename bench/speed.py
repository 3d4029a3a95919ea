#!/usr/bin/env python3
"""Speed side by side: quadcage, Instant Meshes and an OpenSubdiv Far reference, in one interleaved run.

Rows (wall seconds, best of --runs, each job run once per round, rounds interleaved so that a slow
spell of the shared machine hits every method alike):

  remesh, one thread     quadcage remesh IN -o OUT --target-faces N --threads 1
                         vs Instant Meshes pure (-d -t 1 -f N/4: ~N quads) and -D (-d -t 1 -D -f N)
  --pure-quad            quadcage remesh ... --pure-quad --threads 1 vs Instant Meshes pure
  two threads            quadcage remesh ... --threads 2 (speed-up over one thread)
  large input            a 1.6M-triangle input (crank.off, 100k triangles, split 1:4 twice; written
                         once into --work) to 20,000 faces on two threads vs Instant Meshes -t 2
                         (pure, -f 5000), wall time and peak memory (/usr/bin/time %M)
  subdivision            level 3 + limit of the elephant --pure-quad cage (10,762 quads):
                         quadcage subdivide --levels 3 --limit and export .glb, vs OpenSubdiv Far
                         (refine + Limit) timed by bench_subdiv's BM_OpenSubdivFarCageFile; and
                         subdivide on the quad-dominant cage at the same size (its T-vertices)

Models (fertility 9486, rockerarm 6132, kitten 3916, elephant 10450, hand 8000 faces) from
$QC_TEST_DATA/meshes (default ../shared), peers from $QC_TEST_DATA/peers; a missing mesh, peer or
bench binary is skipped with a message. Steal time (/proc/stat) is read around every run; the best
run is taken over the runs with less than 5% stolen when there are any (bench/align_speed.py).

    python3 bench/speed.py [--build build] [--data ../shared] [--work /tmp/quadcage-speed]
        [--runs 3] [--rows remesh,pure,threads,large,subdiv] [--models fertility,...]
        [--json FILE] [--results docs/RESULTS.md]

`--results FILE` writes the tables as the `speed` section of FILE (between `<!-- speed:begin -->`
and `<!-- speed:end -->`; bench/table1.py keeps it when it regenerates the file).
"""
import argparse, json, os, re, subprocess, sys, tempfile, time

from bench_common import read_mesh, replace_section, write_obj

MODELS = [("fertility", "fertility.off", 9486), ("rockerarm", "rockerarm.off", 6132),
          ("kitten", "kitten.obj", 3916), ("elephant", "elephant.off", 10450), ("hand", "hand.obj", 8000)]
# The acceptance ratio is taken over these three together.
RATIO_MODELS = ("fertility", "elephant", "kitten")


def cpu_times():
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return sum(v), (v[7] if len(v) > 7 else 0)


def timed(cmd, env=None, timeout=1800):
    """Runs cmd under /usr/bin/time; returns (seconds, peak MB, steal fraction, stdout) or raises."""
    with tempfile.NamedTemporaryFile("r", suffix=".time") as tf:
        t0, s0 = cpu_times()
        w0 = time.time()
        p = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", tf.name] + cmd, capture_output=True, text=True,
                           env=env, timeout=timeout)
        wall = time.time() - w0
        t1, s1 = cpu_times()
        if p.returncode != 0:
            raise RuntimeError("%s: exit %d: %s" % (os.path.basename(cmd[0]), p.returncode, p.stderr.strip()[-300:]))
        lines = [l for l in open(tf.name).read().split() if l.strip().isdigit()]
        mb = int(lines[-1]) / 1024.0 if lines else float("nan")
    return wall, mb, (s1 - s0) / max(1, t1 - t0), p.stdout


def best(samples):
    calm = [s for s in samples if s["steal"] < 0.05]
    pool = calm or samples
    return min(pool, key=lambda s: s["seconds"]) if pool else None


def obj_of(src, work):
    """The peers read OBJ only: src itself, or an OBJ copy of it in work (written once)."""
    if src.lower().endswith(".obj"):
        return src
    out = os.path.join(work, os.path.splitext(os.path.basename(src))[0] + ".obj")
    if not os.path.exists(out):
        write_obj(out, *read_mesh(src))
    return out


def split_1_to_4_twice(src, dst):
    """crank.off split 1:4 twice (edge midpoints), written as OBJ: the 1.6M-triangle input."""
    V, F = read_mesh(src)
    for _ in range(2):
        mid = {}
        def m(a, b):
            key = (a, b) if a < b else (b, a)
            if key not in mid:
                mid[key] = len(V)
                V.append(tuple(0.5 * (V[a][c] + V[b][c]) for c in range(3)))
            return mid[key]
        G = []
        for a, b, c in F:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            G += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
        F = G
    write_obj(dst, V, F)
    return len(F)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(root, "build"))
    ap.add_argument("--data", default=os.environ.get("QC_TEST_DATA", os.path.join(root, "..", "shared")))
    ap.add_argument("--work", default="/tmp/quadcage-speed")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--rows", default="remesh,pure,threads,large,subdiv")
    ap.add_argument("--models", default=",".join(m[0] for m in MODELS))
    ap.add_argument("--json")
    ap.add_argument("--results")
    a = ap.parse_args()
    rows = set(a.rows.split(","))
    qc = os.path.join(a.build, "bin", "quadcage")
    bench_subdiv = os.path.join(a.build, "bin", "bench_subdiv")
    if not os.path.exists(qc):
        sys.exit("error: %s not found (build first)" % qc)
    peers = os.path.join(a.data, "peers")
    im = os.path.join(peers, "instant-meshes")
    have_im = os.path.exists(im)
    if not have_im:
        print("speed: Instant Meshes not found in %s: its columns are skipped" % peers, file=sys.stderr)
    os.makedirs(a.work, exist_ok=True)
    meshes = os.path.join(a.data, "meshes")

    # Jobs: name -> command (+ env); the rounds run every job once, in order.
    jobs = {}
    models = []
    for name, fname, n in MODELS:
        if name not in a.models.split(","):
            continue
        src = os.path.join(meshes, fname)
        if not os.path.exists(src):
            print("speed: %s not found, skipped" % src, file=sys.stderr)
            continue
        models.append((name, n))
        src_obj = obj_of(src, a.work)
        out = lambda tag: os.path.join(a.work, "%s.%s.obj" % (name, tag))
        if rows & {"remesh", "threads"}:
            jobs[(name, "qc1")] = [qc, "remesh", src, "-o", out("qc1"), "--target-faces", str(n), "--threads", "1", "--quiet"]
        if "threads" in rows:
            jobs[(name, "qc2")] = [qc, "remesh", src, "-o", out("qc2"), "--target-faces", str(n), "--threads", "2", "--quiet"]
        if "pure" in rows:
            jobs[(name, "qcpq")] = [qc, "remesh", src, "-o", out("qcpq"), "--target-faces", str(n), "--pure-quad",
                                    "--threads", "1", "--quiet"]
        if have_im and rows & {"remesh", "pure"}:
            jobs[(name, "im")] = [im, src_obj, "-o", out("im"), "-d", "-t", "1", "-f", str(n // 4)]
        if have_im and "remesh" in rows:
            jobs[(name, "imd")] = [im, src_obj, "-o", out("imd"), "-d", "-t", "1", "-D", "-f", str(n)]
    if "large" in rows:
        crank = os.path.join(meshes, "crank.off")
        big = os.path.join(a.work, "crank_x16.obj")
        if os.path.exists(crank):
            if not os.path.exists(big):
                print("speed: writing the 1.6M-triangle input %s" % big, file=sys.stderr)
                split_1_to_4_twice(crank, big)
            jobs[("large", "qc2")] = [qc, "remesh", big, "-o", os.path.join(a.work, "large.qc2.obj"), "--target-faces",
                                      "20000", "--threads", "2", "--quiet"]
            if have_im:
                jobs[("large", "im2")] = [im, big, "-o", os.path.join(a.work, "large.im2.obj"), "-d", "-t", "2",
                                          "-f", "5000"]
        else:
            print("speed: %s not found: the large row is skipped" % crank, file=sys.stderr)
    cage = None
    if "subdiv" in rows:
        ele = os.path.join(meshes, "elephant.off")
        cage = os.path.join(a.work, "elephant_pq_cage.obj")
        if os.path.exists(ele):
            if not os.path.exists(cage):
                subprocess.run([qc, "remesh", ele, "-o", cage, "--target-faces", "10450", "--pure-quad", "--threads",
                                "1", "--quiet"], check=True)
            jobs[("subdiv", "qc")] = [qc, "subdivide", cage, "-o", os.path.join(a.work, "sub.obj"), "--levels", "3",
                                      "--limit", "--quiet"]
            # The quad-dominant cage of the same model and size: T-vertices (§5) against the T-free cage.
            tcage = os.path.join(a.work, "elephant_qd_cage.obj")
            if not os.path.exists(tcage):
                subprocess.run([qc, "remesh", ele, "-o", tcage, "--target-faces", "10450", "--threads", "1",
                                "--quiet"], check=True)
            jobs[("subdiv", "qct")] = [qc, "subdivide", tcage, "-o", os.path.join(a.work, "subt.obj"), "--levels",
                                       "3", "--limit", "--quiet"]
            jobs[("subdiv", "glb")] = [qc, "export", cage, "-o", os.path.join(a.work, "sub.glb"), "--levels", "3",
                                       "--quiet"]
            if os.path.exists(bench_subdiv):
                jobs[("subdiv", "far")] = [bench_subdiv, "--benchmark_filter=BM_OpenSubdivFarCageFile"]
            else:
                print("speed: %s not found: no OpenSubdiv Far reference" % bench_subdiv, file=sys.stderr)
        else:
            cage = None

    samples = {k: [] for k in jobs}
    env = dict(os.environ, QC_BENCH_CAGE=cage or "", QC_BENCH_LEVELS="3")
    for r in range(a.runs):
        for k, cmd in jobs.items():
            try:
                s, mb, steal, so = timed(cmd, env=env)
            except (RuntimeError, subprocess.TimeoutExpired) as e:
                print("speed: %s %s: %s" % (k[0], k[1], e), file=sys.stderr)
                continue
            if k == ("subdiv", "far"):  # the benchmark's own time: refine + limit, no file reading
                m = re.search(r"BM_OpenSubdivFarCageFile\S*\s+([0-9.]+) ms", so)
                if m:
                    s = float(m.group(1)) / 1000.0
            samples[k].append({"seconds": s, "peak_mb": mb, "steal": steal})
            print("speed: round %d %s %s: %.2f s, %.0f MB, steal %.1f%%" % (r + 1, k[0], k[1], s, mb, 100 * steal),
                  file=sys.stderr)
    res = {"%s/%s" % k: best(v) for k, v in samples.items()}
    md = write_md(res, models, a.runs)
    print(md)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"runs": a.runs, "best": res, "samples": {"%s/%s" % k: v for k, v in samples.items()}}, f, indent=1)
    if a.results:
        replace_section(a.results, "speed", "## Speed beside the peers\n\n" + md.strip())
        print("speed: wrote the section into " + a.results, file=sys.stderr)


def write_md(res, models, runs):
    def s(key):
        r = res.get(key)
        return r["seconds"] if r else None
    def f(x, fmt="%.2f"):
        return fmt % x if x is not None else "—"
    def ratio(a, b):
        return "%.2f×" % (a / b) if a is not None and b else "—"
    L = ["Generated by `python3 bench/speed.py` (best of %d interleaved rounds, wall seconds on this "
         "machine class; ratios are quadcage over the peer, below 1 = quadcage faster)." % runs, "",
         "| model (faces) | quadcage 1 thread | IM pure | ratio | IM -D | ratio | --pure-quad | ratio to IM | 2 threads | speed-up |",
         "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    tot = {"qc1": 0.0, "im": 0.0, "qcpq": 0.0, "qc2": 0.0}
    complete = {k: True for k in tot}
    for name, n in models:
        q1, i1, id1, pq, q2 = (s("%s/%s" % (name, t)) for t in ("qc1", "im", "imd", "qcpq", "qc2"))
        L.append("| %s (%d) | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            name, n, f(q1), f(i1), ratio(q1, i1), f(id1), ratio(q1, id1), f(pq), ratio(pq, i1), f(q2),
            ratio(q1, q2)))
        if name in RATIO_MODELS:
            for k, v in (("qc1", q1), ("im", i1), ("qcpq", pq), ("qc2", q2)):
                if v is None:
                    complete[k] = False
                else:
                    tot[k] += v
    if all(complete.values()) and tot["im"] > 0:
        L += ["", "Over %s together: quad-dominant / Instant Meshes %.2f×, --pure-quad / Instant Meshes %.2f×, "
              "two threads over one %.2f×." % (", ".join(RATIO_MODELS), tot["qc1"] / tot["im"],
                                                  tot["qcpq"] / tot["im"], tot["qc1"] / max(1e-9, tot["qc2"]))]
    lq, li = res.get("large/qc2"), res.get("large/im2")
    if lq or li:
        L += ["", "| large input (1.6M triangles → 20k faces, 2 threads) | seconds | peak MB |", "|---|---:|---:|"]
        for lab, r in (("quadcage", lq), ("Instant Meshes -t 2", li)):
            if r:
                L.append("| %s | %.1f | %.0f |" % (lab, r["seconds"], r["peak_mb"]))
    sq, sg, sf = res.get("subdiv/qc"), res.get("subdiv/glb"), res.get("subdiv/far")
    st = res.get("subdiv/qct")
    if sq or sf:
        L += ["", "| level 3 + limit of the elephant --pure-quad cage | seconds | peak MB |", "|---|---:|---:|"]
        for lab, r in (("quadcage subdivide --limit", sq), ("quadcage export .glb", sg),
                       ("OpenSubdiv Far refine + Limit (bench_subdiv)", sf),
                       ("quadcage subdivide --limit, the quad-dominant cage (T-vertices)", st)):
            if r:
                L.append("| %s | %.2f | %.0f |" % (lab, r["seconds"], r["peak_mb"]))
        notes = []
        if sq and sf:
            notes.append("subdivide / Far: %.1f×" % (sq["seconds"] / sf["seconds"]))
        if sq and st:
            notes.append("T-vertex cage / T-free cage: %.2f×" % (st["seconds"] / sq["seconds"]))
        if sq and sg:
            notes.append("export .glb / subdivide: %.2f×" % (sg["seconds"] / sq["seconds"]))
        if notes:
            L += ["", "; ".join(notes) + "."]
    return "\n".join(L) + "\n"


if __name__ == "__main__":
    main()
