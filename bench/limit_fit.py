#!/usr/bin/env python3
"""Limit-surface fitting on the shared models: the cage and its level-2 limit surface, unfitted and fitted.

For every case (Table-1 sizes, 1000 faces, --pure-quad) runs, one thread:

    quadcage remesh IN -o CAGE --target-faces N --threads 1 [--pure-quad] --report R   (stage seconds)
    quadcage fit CAGE --ref IN -o FITTED --report F     (fit seconds, level-2 limit before and after)
    quadcage stats X --ref IN --json                    for the cage and the fitted cage
    quadcage render X --ref IN --deviation --levels 2 --max P  (P = 5 x the unfitted limit RMS)

and writes a markdown table: cage RMS / Hausdorff, limit RMS / Hausdorff unfitted and fitted (% of
the input's diagonal), the RMS ratio, the cage's mean angle deviation before and after, flipped
limit faces, and the seconds of the fit stage (fit.seconds of the report, the same code as remesh
--fit-limit's stage) beside the pipeline's own (timings_seconds.total of the remesh report).
`--results FILE` writes it as the
`limit_fit` section of FILE (between `<!-- limit_fit:begin -->` and `<!-- limit_fit:end -->`,
bench/table1.py keeps it) with the deviation pictures in `--pictures` (default results/ beside it).

    python3 bench/limit_fit.py [--build build] [--data ../shared] [--work /tmp/quadcage-limit-fit]
        [--cases fertility@9486,...] [--results docs/RESULTS.md [--pictures DIR]]
"""
import argparse, json, os, subprocess, sys, time

from bench_common import replace_section

CASES = [("fertility", "fertility.off", 9486, False), ("rockerarm", "rockerarm.off", 6132, False),
         ("kitten", "kitten.obj", 3916, False), ("elephant", "elephant.off", 10450, False),
         ("hand", "hand.obj", 8000, False), ("fertility", "fertility.off", 1000, False),
         ("kitten", "kitten.obj", 1000, False), ("fertility", "fertility.off", 9486, True),
         ("kitten", "kitten.obj", 1000, True)]


def run(cmd):
    t = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("%s: %s" % (" ".join(cmd[:3]), p.stderr.strip()[-300:]))
    return p.stdout, time.time() - t


def stats(qc, mesh, ref, limit):
    out, _ = run([qc, "stats", mesh, "--ref", ref, "--json", "--threads", "1"] + (["--limit", "--levels", "2"] if limit else []))
    return json.loads(out)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(root, "build"))
    ap.add_argument("--data", default=os.environ.get("QC_TEST_DATA", os.path.join(root, "..", "shared")))
    ap.add_argument("--work", default="/tmp/quadcage-limit-fit")
    ap.add_argument("--cases", default="")
    ap.add_argument("--results")
    ap.add_argument("--pictures")
    a = ap.parse_args()
    qc = os.path.join(a.build, "bin", "quadcage")
    if not os.path.exists(qc):
        sys.exit("error: %s not found (build first)" % qc)
    os.makedirs(a.work, exist_ok=True)
    wanted = [c for c in a.cases.split(",") if c]
    rows = []
    for name, fname, n, pq in CASES:
        label = "%s@%d%s" % (name, n, "-pq" if pq else "")
        if wanted and label not in wanted:
            continue
        src = os.path.join(a.data, "meshes", fname)
        if not os.path.exists(src):
            print("limit_fit: %s not found, skipped" % src, file=sys.stderr)
            continue
        cage, fitted = os.path.join(a.work, label + ".obj"), os.path.join(a.work, label + ".fitted.obj")
        try:
            rrep, frep = cage + ".report.json", fitted + ".report.json"
            run([qc, "remesh", src, "-o", cage, "--target-faces", str(n), "--threads", "1", "--quiet", "--report", rrep]
                + (["--pure-quad"] if pq else []))
            run([qc, "fit", cage, "--ref", src, "-o", fitted, "--quiet", "--report", frep])
            with open(rrep) as f:
                t_remesh = json.load(f)["timings_seconds"]["total"]
            with open(frep) as f:
                fr = json.load(f)
            t_fit = fr["fit"]["seconds"]
            lu, lf = {"limit": fr["limit_before"]}, {"limit": fr["limit_after"]}
            c, cf = stats(qc, cage, src, False), stats(qc, fitted, src, False)
        except RuntimeError as e:
            print("limit_fit: %s: %s" % (label, e), file=sys.stderr)
            continue
        r = {"label": label, "faces": c["faces"], "cage_rms": c["rms_pct"], "cage_h": c["hausdorff_pct"],
             "lim_rms": lu["limit"]["rms_pct"], "lim_h": lu["limit"]["hausdorff_pct"],
             "fit_rms": lf["limit"]["rms_pct"], "fit_h": lf["limit"]["hausdorff_pct"],
             "ang": c["angle_dev_deg"], "ang_fit": cf["angle_dev_deg"],
             "flip": lu["limit"]["flipped_pct"], "flip_fit": lf["limit"]["flipped_pct"],
             "t_remesh": t_remesh, "t_fit": t_fit, "cage": cage, "fitted": fitted, "src": src}
        rows.append(r)
        print("limit_fit: %s: limit RMS %.3f -> %.3f, Hausdorff %.3f -> %.3f (cage %.3f), %.1f s fit / %.1f s remesh" % (
            label, r["lim_rms"], r["fit_rms"], r["lim_h"], r["fit_h"], r["cage_h"], t_fit, t_remesh), file=sys.stderr)
    L = ["Generated by `python3 bench/limit_fit.py`: cages of `quadcage remesh --threads 1`, fitted by `quadcage "
         "fit` with its defaults, measured by `quadcage stats --ref IN [--limit --levels 2]` (% of the input's "
         "diagonal; limit = the level-2 Catmull-Clark limit surface, what a DCC shows after subdividing; the "
         "limit columns from `quadcage fit --report`, the same measurement as `stats --limit`). Seconds: the fit "
         "stage (`fit.seconds`, the code of `remesh --fit-limit`'s last stage) beside the pipeline stages that "
         "made the cage (`timings_seconds.total` of `remesh --report`); one thread, one run, a shared machine.", "",
         "| cage | faces | cage RMS | limit RMS | fitted | ratio | cage Hausdorff | limit Hausdorff | fitted | "
         "angle dev | fitted | limit flipped % | fitted | fit s | remesh s |",
         "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        L.append("| %s | %d | %.3f | %.3f | %.3f | %.2f | %.3f | %.3f | %.3f | %.2f | %.2f | %.3f | %.3f | %.1f | %.1f |" % (
            r["label"], r["faces"], r["cage_rms"], r["lim_rms"], r["fit_rms"], r["fit_rms"] / max(1e-12, r["lim_rms"]),
            r["cage_h"], r["lim_h"], r["fit_h"], r["ang"], r["ang_fit"], r["flip"], r["flip_fit"], r["t_fit"],
            r["t_remesh"]))
    md = "\n".join(L) + "\n"
    print(md)
    if a.results:
        write_section(a, rows, md, qc)


def write_section(a, rows, md, qc):
    pictures = a.pictures or os.path.join(os.path.dirname(os.path.abspath(a.results)), "results")
    os.makedirs(pictures, exist_ok=True)
    L = ["## Limit surface: unfitted and fitted", "", md.strip(), "",
         "Pictures: the level-2 limit surface coloured by its distance to the input (blue 0, white half, red "
         "5 × the unfitted limit RMS), unfitted left, fitted right.", ""]
    for r in rows:
        if r["label"].endswith("-pq") or "@1000" in r["label"]:
            continue
        top = "%.4f" % (5 * r["lim_rms"])
        cells = []
        for tag, cage in (("unfitted", r["cage"]), ("fitted", r["fitted"])):
            png = os.path.join(pictures, "limit_%s_%s.png" % (r["label"].replace("@", "_"), tag))
            try:
                run([qc, "render", cage, "--ref", r["src"], "--deviation", "--levels", "2", "--max", top, "-o", png,
                     "--size", "640x480", "--quiet"])
            except RuntimeError as e:
                print("limit_fit: render %s: %s" % (r["label"], e), file=sys.stderr)
                continue
            cells.append("![%s %s](%s)" % (r["label"], tag, os.path.relpath(png, os.path.dirname(os.path.abspath(a.results)))))
        L.append("### %s\n\n%s\n" % (r["label"], " ".join(cells)))
    replace_section(a.results, "limit_fit", "\n".join(L))
    print("limit_fit: wrote the section into " + a.results, file=sys.stderr)


if __name__ == "__main__":
    main()
