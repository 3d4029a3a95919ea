#!/usr/bin/env python3
"""Quality at the cage's own scale (coarse cages, noisy scans): quadcage beside Instant Meshes and QuadriFlow.

For every case (a shared mesh at a coarse target, or a noisy input generated here) runs, each once and
on one thread, sequentially:

    quadcage remesh IN -o OUT --target-faces N --threads 1 --report R.json [--feature-angle DEG]
    instant-meshes IN.obj -o OUT.obj -d -t 1 -f N/4        (IM pure: splits once at the end)
    instant-meshes IN.obj -o OUT.obj -d -t 1 -D -f N       (IM -D: quad-dominant)
    quadriflow -i IN.obj -o OUT.obj -f N

and measures every output with `quadcage stats OUT --ref IN --json --threads 1` (docs/metrics.md):

  geo quads     `quad_pct_with_t`: faces with four corners once the flat (> 160°, tangent plane)
                corners at T-vertices are dropped, i.e. quads + t_quads, per face listed.
  angle dev     mean |corner − 90°| over the *geometric* quads. NOT in the stats JSON, computed here
                from the OBJ: `angle_dev_deg` of stats covers only faces with 4 listed indices; here
                T-quads count too, each with its four real corners (the sides that run through
                T-vertices are taken corner to corner). T-vertices are found exactly as stats does
                (interior, valence 3, an incident corner above 160° in the tangent plane whose normal
                is the sum of the incident faces' Newell vectors). For meshes without T-vertices the
                value equals stats' `angle_dev_deg`; both are in the --json output (`angle_dev_geo_deg`,
                `stats.angle_dev_deg`), and the geometric-quad count computed here is checked
                against stats' quads + t_quads (`geo_quads_check`).
  irregular     `irregular_pct`: interior vertices of valence ≠ 4, T-vertices not counted.
  Hausdorff     `hausdorff_pct` (% of the reference's diagonal) against the input the method saw; for
                noisy inputs also against the clean surface (`hausdorff_clean_pct`).
  faces         `faces`.
  torus         alignment error to the analytic principal directions, computed here (stats has no
                such measure): for every edge of the output (each once), the angle in the tangent plane
                at the edge's midpoint between the edge and the nearer of the torus' parallel
                (around the axis) and meridian directions; mean in degrees.

Noisy inputs (generated deterministically, `--seed`): every vertex moves along its area-weighted vertex
normal by a Gaussian of σ = `--noise` (default 0.2) % of the bounding-box diagonal. They are written as
OBJ into `--work` (default /tmp/quadcage-cage-quality), never into the repository, together with the
OBJ copies of OFF inputs the peers need, every output and every quadcage report.

    python3 bench/cage_quality.py [--quadcage build/bin/quadcage] [--data ../shared] [--work DIR]
        [--cases fertility@1000,...] [--methods quadcage,im,imd,qf] [--noise 0.2] [--seed 1]
        [--feature-angle DEG] [--timeout 600] [--out FILE.md] [--json FILE.json]
        [--results docs/RESULTS.md [--pictures docs/results]]

`--results FILE` writes the tables as a section of FILE (between `<!-- cage_quality:begin -->` and
`<!-- cage_quality:end -->`, replaced when present, else appended; bench/table1.py keeps it when it
regenerates the file), with a picture of each quadcage cage rendered by `quadcage render` into
`--pictures` (default: results/ next to FILE).

Meshes come from $QC_TEST_DATA/meshes (default ../shared relative to the checkout), peers from
$QC_TEST_DATA/peers; a missing mesh or peer is skipped with a message. Cases run smallest first as
listed in CASES; `--cases` takes names as printed (e.g. `fertility@1000,torus-noisy@3000`).
Quality only: each run once, no timing repeats (the seconds in --json are single runs on a shared VM).
"""
import argparse, json, math, os, random, subprocess, sys, time, zlib

from bench_common import read_mesh, replace_section, write_obj

# (case name, mesh file in meshes/ or "torus", target faces, noisy?)
CASES = [
    ("fertility@1000", "fertility.off", 1000, False),
    ("kitten@1000", "kitten.obj", 1000, False),
    ("rockerarm@1000", "rockerarm.off", 1000, False),
    ("fandisk@1000", "fandisk.off", 1000, False),
    ("bunny@1000", "bunny.off", 1000, False),
    ("rockerarm@1500", "rockerarm.off", 1500, False),
    ("camelhead@2000", "camelhead.off", 2000, False),
    ("bunny@2000", "bunny.off", 2000, False),
    ("elephant@2500", "elephant.off", 2500, False),
    ("torus@3000", "torus", 3000, False),
    ("torus-noisy@3000", "torus", 3000, True),
    ("fertility@8000", "fertility.off", 8000, False),
    ("fertility-noisy@8000", "fertility.off", 8000, True),
    ("elephant@8000", "elephant.off", 8000, False),
    ("elephant-noisy@8000", "elephant.off", 8000, True),
    # CAD: the feature curves must survive the noise.
    ("fandisk@3000", "fandisk.off", 3000, False),
    ("fandisk-noisy@3000", "fandisk.off", 3000, True),
    ("casting@3000", "casting.off", 3000, False),
    ("casting-noisy@3000", "casting.off", 3000, True),
    # A CAD tessellation (fans and strips across whole faces) with close parallel creases.
    ("crank@8000", "crank.off", 8000, False),
    ("crank-noisy@8000", "crank.off", 8000, True),
]
METHODS = [("quadcage", "quadcage"), ("im", "Instant Meshes pure"), ("imd", "Instant Meshes -D"),
           ("qf", "QuadriFlow")]
TORUS_R, TORUS_r, TORUS_NU, TORUS_NV = 1.0, 0.4, 180, 72  # 25,920 triangles


def sub(a, b): return (a[0] - b[0], a[1] - b[1], a[2] - b[2])
def add(a, b): return (a[0] + b[0], a[1] + b[1], a[2] + b[2])
def dot(a, b): return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
def norm(a): return math.sqrt(dot(a, a))
def scale(a, s): return (a[0] * s, a[1] * s, a[2] * s)
def angle(u, v): return math.degrees(math.atan2(norm(cross(u, v)), dot(u, v)))


def bbox_diag(V):
    lo = [min(v[k] for v in V) for k in range(3)]
    hi = [max(v[k] for v in V) for k in range(3)]
    return math.dist(lo, hi)


def newell(V, face):
    n = (0.0, 0.0, 0.0)
    p0 = V[face[0]]
    for i in range(1, len(face) - 1):
        n = add(n, cross(sub(V[face[i]], p0), sub(V[face[i + 1]], p0)))
    return n


def add_noise(V, F, sigma_pct, seed):
    """Every vertex along its area-weighted normal by N(0, σ), σ = sigma_pct % of the diagonal."""
    sigma = sigma_pct / 100.0 * bbox_diag(V)
    N = [(0.0, 0.0, 0.0)] * len(V)
    for face in F:
        n = newell(V, face)
        for i in face:
            N[i] = add(N[i], n)
    rng = random.Random(seed)
    out = []
    for v, n in zip(V, N):
        l = norm(n)
        d = rng.gauss(0.0, sigma)
        out.append(add(v, scale(n, d / l)) if l > 0 else v)
    return out


def make_torus():
    V, F = [], []
    for i in range(TORUS_NU):
        u = 2 * math.pi * i / TORUS_NU
        for j in range(TORUS_NV):
            w = 2 * math.pi * j / TORUS_NV
            c = TORUS_R + TORUS_r * math.cos(w)
            V.append((c * math.cos(u), c * math.sin(u), TORUS_r * math.sin(w)))
    for i in range(TORUS_NU):
        for j in range(TORUS_NV):
            a = i * TORUS_NV + j
            b = ((i + 1) % TORUS_NU) * TORUS_NV + j
            c = ((i + 1) % TORUS_NU) * TORUS_NV + (j + 1) % TORUS_NV
            d = i * TORUS_NV + (j + 1) % TORUS_NV
            F += [[a, b, c], [a, c, d]]
    return V, F


# ---------------------------------------------------------------- measures computed here
def good_faces(F):
    out = []
    for face in F:
        g = []
        for i in face:
            if i not in g:
                g.append(i)
        if len(g) >= 3:
            out.append(g)
    return out


def geometric_quads(V, F, t_angle=160.0):
    """(geo quad count, mean angle deviation over their real corners, faces listed).
    T-vertices as in docs/metrics.md; a face with ≥ 5 indices is a geometric quad when dropping its
    flat corners (> t_angle in the tangent plane) at T-vertices leaves exactly four."""
    G = good_faces(F)
    edge_count, nbrs = {}, {}
    vnormal = {}
    for face in G:
        n = newell(V, face)
        k = len(face)
        for i in range(k):
            a, b = face[i], face[(i + 1) % k]
            e = (a, b) if a < b else (b, a)
            edge_count[e] = edge_count.get(e, 0) + 1
            nbrs.setdefault(a, set()).add(b)
            nbrs.setdefault(b, set()).add(a)
            vnormal[a] = add(vnormal.get(a, (0.0, 0.0, 0.0)), n)
    interior = {v: all(edge_count[(v, w) if v < w else (w, v)] == 2 for w in ns) for v, ns in nbrs.items()}

    def tangent_corner(face, i):
        v = face[i]
        n = vnormal[v]
        l = norm(n)
        e1, e2 = sub(V[face[(i + 1) % len(face)]], V[v]), sub(V[face[i - 1]], V[v])
        if l > 0:
            n = scale(n, 1 / l)
            e1 = sub(e1, scale(n, dot(e1, n)))
            e2 = sub(e2, scale(n, dot(e2, n)))
        return angle(e1, e2)

    tv = set()
    for face in G:
        for i, v in enumerate(face):
            if v not in tv and interior[v] and len(nbrs[v]) == 3 and tangent_corner(face, i) > t_angle:
                tv.add(v)
    count, devs = 0, []
    for raw in F:
        face = good_faces([raw])
        if not face:
            continue
        face = face[0]
        if len(raw) == 4:
            corners = face if len(face) == 4 else None
            count += 1  # stats counts every face with 4 listed indices as a quad
        elif len(face) >= 5:
            corners = [v for i, v in enumerate(face) if not (v in tv and tangent_corner(face, i) > t_angle)]
            if len(corners) != 4:
                continue
            count += 1
        else:
            continue
        if corners is None:
            continue
        P = [V[v] for v in corners]
        if any(norm(sub(P[i], P[(i + 1) % 4])) == 0 for i in range(4)):
            continue
        for i in range(4):
            devs.append(abs(angle(sub(P[(i + 1) % 4], P[i]), sub(P[i - 1], P[i])) - 90.0))
    return count, (sum(devs) / len(devs) if devs else None), len(F)


def torus_alignment(V, F):
    """Mean angle (degrees) of the output's edges to the nearer analytic principal direction."""
    edges = set()
    for face in good_faces(F):
        for i in range(len(face)):
            a, b = face[i], face[(i + 1) % len(face)]
            edges.add((a, b) if a < b else (b, a))
    errs = []
    for a, b in edges:
        m = scale(add(V[a], V[b]), 0.5)
        e = sub(V[b], V[a])
        phi = math.atan2(m[1], m[0])
        t1 = (-math.sin(phi), math.cos(phi), 0.0)  # parallel
        c = (TORUS_R * math.cos(phi), TORUS_R * math.sin(phi), 0.0)
        n = sub(m, c)
        ln = norm(n)
        if ln == 0 or norm(e) == 0:
            continue
        n = scale(n, 1 / ln)
        t2 = cross(n, t1)  # meridian
        x, y = abs(dot(e, t1)), abs(dot(e, t2))
        th = math.degrees(math.atan2(y, x))
        errs.append(min(th, 90.0 - th))
    return sum(errs) / len(errs) if errs else None


# ---------------------------------------------------------------- runs
def run(cmd, timeout):
    t = time.time()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, p.stderr, time.time() - t
    except subprocess.TimeoutExpired:
        return -1, "", "timeout after %d s" % timeout, time.time() - t


def method_cmd(m, a, peers, src, src_obj, out, rep, target):
    if m == "quadcage":
        c = [a.quadcage, "remesh", src, "-o", out, "--target-faces", str(target), "--threads", "1",
             "--quiet", "--report", rep]
        return c + (["--feature-angle", str(a.feature_angle)] if a.feature_angle is not None else [])
    im = os.path.join(peers, "instant-meshes")
    if m == "im":
        return [im, src_obj, "-o", out, "-d", "-t", "1", "-f", str(max(1, target // 4))]
    if m == "imd":
        return [im, src_obj, "-o", out, "-d", "-t", "1", "-D", "-f", str(target)]
    return [os.path.join(peers, "quadriflow"), "-i", src_obj, "-o", out, "-f", str(target)]


def measure(a, out, ref, clean_ref):
    rc, so, se, _ = run([a.quadcage, "stats", out, "--ref", ref, "--json", "--threads", "1", "--quiet"], a.timeout)
    if rc != 0:
        return {"error": "stats: " + se.strip()[:200]}, None, None
    st = json.loads(so)
    V, F = read_mesh(out)
    geo, dev, nf = geometric_quads(V, F)
    r = {"faces": st["faces"], "geo_quads_pct": st["quad_pct_with_t"], "angle_dev_geo_deg": dev,
         "irregular_pct": st["irregular_pct"], "hausdorff_pct": st.get("hausdorff_pct"),
         "flipped_pct": st.get("flipped_pct"),
         "geo_quads_check": geo == st["quads"] + st.get("t_quads", 0),
         "stats": {k: st.get(k) for k in ("faces", "quads", "t_quads", "triangles", "ngons", "quad_pct",
                                          "quad_pct_with_t", "angle_dev_deg", "planarity_deg",
                                          "t_vertices", "irregular_vertices", "irregular_pct",
                                          "interior_vertices", "hausdorff_pct", "rms_pct", "flipped_pct",
                                          "scaled_jacobian_min", "genus", "components", "boundary_loops")}}
    if clean_ref:
        rc, so, se, _ = run([a.quadcage, "stats", out, "--ref", clean_ref, "--json", "--threads", "1", "--quiet"],
                            a.timeout)
        r["hausdorff_clean_pct"] = json.loads(so).get("hausdorff_pct") if rc == 0 else None
    return r, V, F


def report_summary(rep):
    try:
        R = json.load(open(rep))
    except (OSError, ValueError):
        return None
    def g(*keys):
        d = R
        for k in keys:
            d = d.get(k) if isinstance(d, dict) else None
        return d
    return {"feature_edges": g("features", "feature_edges"), "corners": g("features", "corners"),
            "iso_feature_edges": g("isotropic", "feature_edges"), "iso_vertices": g("isotropic", "vertices"),
            "iso_fraction_below_30deg": g("isotropic", "fraction_below_30deg"),
            "field_singularities": g("cross_field", "singularities"),
            "align_final_error_deg": (g("alignment", "iterations") or [{}])[-1].get("mean_error_deg"),
            "extraction": R.get("extraction"), "output": R.get("output"),
            "post": {k: g("postprocess", k) for k in ("faces_before", "faces_after", "quads_before", "quads_after",
                                                      "t_vertices_before", "t_vertices_after", "merges",
                                                      "splits", "t_extended", "t_removed", "runs")},
            "post_pairing": g("postprocess", "defect_pairing"),
            "post_angle_dev": g("postprocess", "mean_angle_deviation_deg"),
            "timings_seconds": R.get("timings_seconds")}


def fmt_cell(r):
    if not r or "error" in r:
        return "failed" if r else "—"
    dev = "%.1f°" % r["angle_dev_geo_deg"] if r["angle_dev_geo_deg"] is not None else "-"
    return "%.1f%% / %s / %.1f%%" % (r["geo_quads_pct"], dev, r["irregular_pct"])


def write_md(results, a, methods):
    names = dict(METHODS)
    L = ["Generated by `python3 bench/cage_quality.py`. Each cell: geometric quads (quads + "
         "T-quads, %% of faces) / mean angle deviation of the geometric quads / irregular vertices "
         "(interior valence ≠ 4, T-vertices not counted, %%). Noisy inputs: Gaussian normal noise, "
         "σ = %g%% of the diagonal, seed %d. One thread, one run each." % (a.noise, a.seed), "",
         "| input | " + " | ".join(names[m] for m in methods) + " |",
         "|---|" + "---|" * len(methods)]
    for c in results:
        L.append("| %s | " % c["label"] + " | ".join(fmt_cell(c["runs"].get(m)) for m in methods) + " |")
        if c["torus"]:
            L.append("| %s: alignment error to the analytic directions | " % c["label"] + " | ".join(
                ("%.1f°" % c["runs"][m]["torus_align_deg"]) if c["runs"].get(m) and "torus_align_deg" in c["runs"][m]
                else "—" for m in methods) + " |")
    L += ["", "Faces / Hausdorff (% of the diagonal of the input the method saw; noisy: also of the clean "
          "surface) / seconds:", "",
          "| input | " + " | ".join(names[m] for m in methods) + " |", "|---|" + "---|" * len(methods)]
    for c in results:
        cells = []
        for m in methods:
            r = c["runs"].get(m)
            if not r or "error" in r:
                cells.append(r["error"][:60] if r else "—")
                continue
            h = "%.2f%%" % r["hausdorff_pct"]
            if r.get("hausdorff_clean_pct") is not None:
                h += " (clean %.2f%%)" % r["hausdorff_clean_pct"]
            cells.append("%d / %s / %.1f s" % (r["faces"], h, r["seconds"]))
        L.append("| %s | " % c["label"] + " | ".join(cells) + " |")
    L += ["", "quadcage's report per stage: feature edges / corners detected on the input; isotropic M': "
          "vertices, share of triangles with an angle below 30°; cross-field singularities; alignment: "
          "mean error after the last iteration; extraction: quads / triangles / pentagons of faces; "
          "post-processing: valence defects before → after pairing; output: quads / triangles / other "
          "of faces, T-vertices:", ""]
    L += ["| input | features | isotropic | singularities | alignment | extraction | pairing | output |",
          "|---|---|---|---|---|---|---|---|"]
    for c in results:
        r = c["runs"].get("quadcage")
        s = r.get("report") if r and "error" not in r else None
        if not s:
            continue
        ex, op = s.get("extraction") or {}, s.get("output") or {}
        pr = s.get("post_pairing") or {}
        iso = "%s, %.1f%%" % (s["iso_vertices"], 100 * s["iso_fraction_below_30deg"]) \
            if s.get("iso_fraction_below_30deg") is not None else "-"
        al = "%.1f°" % s["align_final_error_deg"] if s.get("align_final_error_deg") is not None else "-"
        L.append("| %s | %s / %s | %s | %s | %s | %s / %s / %s of %s | %s → %s | %s / %s / %s of %s, %s T |" % (
            c["label"], s["feature_edges"], s["corners"], iso, s["field_singularities"], al,
            ex.get("quads"), ex.get("triangles"), ex.get("pentagons"), ex.get("faces"),
            pr.get("defects_before"), pr.get("defects_after"), op.get("quads"), op.get("triangles"),
            op.get("other"), op.get("faces"), op.get("t_vertices")))
    return "\n".join(L) + "\n"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="cases: " + ", ".join(c[0] for c in CASES))
    ap.add_argument("--quadcage", default=os.path.join(root, "build", "bin", "quadcage"))
    ap.add_argument("--data", default=os.environ.get("QC_TEST_DATA", os.path.join(root, "..", "shared")),
                    help="folder with meshes/ and peers/ (default $QC_TEST_DATA or ../shared)")
    ap.add_argument("--work", default="/tmp/quadcage-cage-quality", help="generated inputs, outputs, reports")
    ap.add_argument("--cases", default="", help="comma-separated case names (default: all)")
    ap.add_argument("--methods", default="quadcage,im,imd,qf", help="subset of quadcage,im,imd,qf")
    ap.add_argument("--noise", type=float, default=0.2, help="σ of the normal noise, %% of the diagonal")
    ap.add_argument("--seed", type=int, default=1, help="noise seed (combined with the case's mesh name)")
    ap.add_argument("--feature-angle", type=float, default=None, help="pass --feature-angle to quadcage remesh")
    ap.add_argument("--timeout", type=int, default=600, help="seconds per run")
    ap.add_argument("--out", help="write the markdown table here")
    ap.add_argument("--json", help="write the raw numbers here")
    ap.add_argument("--results", help="write the tables as a section of this markdown file (docs/RESULTS.md)")
    ap.add_argument("--pictures", help="with --results: folder for the pictures (default: results/ beside it)")
    a = ap.parse_args()
    methods = [m for m in a.methods.split(",") if m]
    for m in methods:
        if m not in dict(METHODS):
            ap.error("--methods: unknown %s" % m)
    if not os.path.exists(a.quadcage):
        sys.exit("error: %s not found (build first, or pass --quadcage; it also runs stats)" % a.quadcage)
    peers = os.path.join(a.data, "peers")
    avail = {"quadcage": True, "im": os.path.exists(os.path.join(peers, "instant-meshes")),
             "imd": os.path.exists(os.path.join(peers, "instant-meshes")),
             "qf": os.path.exists(os.path.join(peers, "quadriflow"))}
    for m in methods:
        if not avail[m]:
            print("cage_quality: %s: peer not found in %s, skipped" % (m, peers), file=sys.stderr)
    methods_run = [m for m in methods if avail[m]]
    wanted = [c for c in a.cases.split(",") if c]
    unknown = [c for c in wanted if c not in [x[0] for x in CASES]]
    if unknown:
        ap.error("--cases: unknown %s (known: %s)" % (",".join(unknown), ", ".join(c[0] for c in CASES)))
    os.makedirs(a.work, exist_ok=True)
    results = []
    t_all = time.time()
    for name, fname, target, noisy in CASES:
        if wanted and name not in wanted:
            continue
        base = name.split("@")[0].replace("-noisy", "")
        if fname == "torus":
            V, F = make_torus()
            clean = os.path.join(a.work, "torus.obj")
            write_obj(clean, V, F)
        else:
            clean = os.path.join(a.data, "meshes", fname)
            if not os.path.exists(clean):
                print("cage_quality: %s: %s not found, skipped" % (name, clean), file=sys.stderr)
                continue
            V, F = read_mesh(clean)
        if noisy:
            seed = a.seed * 1000003 + zlib.crc32(base.encode())
            V = add_noise(V, F, a.noise, seed)
            src = os.path.join(a.work, "%s-noise%g-seed%d.obj" % (base, a.noise, a.seed))
            write_obj(src, V, F)
            src_obj = src
        else:
            src = clean
            src_obj = clean if clean.lower().endswith(".obj") else os.path.join(a.work, base + ".obj")
            if src_obj != clean:
                write_obj(src_obj, V, F)
        case = {"case": name, "label": name.replace("@", " @ ") + (" (σ %g%%)" % a.noise if noisy else ""),
                "input": src, "clean": clean, "target_faces": target, "noisy": noisy,
                "torus": fname == "torus", "runs": {}}
        for m in methods_run:
            out = os.path.join(a.work, "%s.%s.obj" % (name, m))
            rep = os.path.join(a.work, "%s.%s.report.json" % (name, m))
            cmd = method_cmd(m, a, peers, src, src_obj, out, rep, target)
            if os.path.exists(out):
                os.remove(out)
            rc, so, se, secs = run(cmd, a.timeout)
            if rc != 0 or not os.path.exists(out):
                r = {"error": "%s failed (%s): %s" % (m, rc, se.strip()[-200:]), "command": cmd}
                print("cage_quality: %s: %s" % (name, r["error"]), file=sys.stderr)
                case["runs"][m] = r
                continue
            r, Vo, Fo = measure(a, out, src, clean if noisy else None)
            if "error" in r:
                print("cage_quality: %s %s: %s" % (name, m, r["error"]), file=sys.stderr)
                case["runs"][m] = r
                continue
            r["seconds"] = secs
            r["command"] = cmd
            r["output"] = out
            if fname == "torus":
                r["torus_align_deg"] = torus_alignment(Vo, Fo)
            if m == "quadcage":
                r["report"] = report_summary(rep)
            case["runs"][m] = r
            print("cage_quality: %s %s: %s, %d faces, Hausdorff %.2f%%, %.1f s%s" % (
                name, m, fmt_cell(r), r["faces"], r["hausdorff_pct"], secs,
                (", torus %.1f°" % r["torus_align_deg"]) if "torus_align_deg" in r else ""), file=sys.stderr)
        results.append(case)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"noise_pct": a.noise, "seed": a.seed, "feature_angle": a.feature_angle,
                       "quadcage": a.quadcage, "cases": results}, f, indent=1)
    md = write_md(results, a, methods)
    print(md)
    print("cage_quality: total %.0f s" % (time.time() - t_all), file=sys.stderr)
    if a.out:
        with open(a.out, "w") as f:
            f.write(md)
    if a.results:
        write_results_section(a, results, md)


def write_results_section(a, results, md):
    """The tables and a picture per quadcage cage as the cage_quality section of a.results."""
    pictures = a.pictures or os.path.join(os.path.dirname(os.path.abspath(a.results)), "results")
    os.makedirs(pictures, exist_ok=True)
    L = ["## Coarse cages and noisy inputs", "",
         "Quality at the cage's own scale: shared meshes at 1000–2500 faces and inputs with generated "
         "normal noise, quadcage beside Instant Meshes (pure quads, and -D quad-dominant) and QuadriFlow "
         "at the same target, measured in the same run. " + md.strip(), "", "### Pictures (quadcage)", ""]
    for c in results:
        r = c["runs"].get("quadcage")
        if not r or "error" in r:
            continue
        stem = "cage_" + c["case"].replace("@", "_")
        png = os.path.join(pictures, stem + ".png")
        rc, _, se, _ = run([a.quadcage, "render", r["output"], "-o", png, "--size", "640x480", "--quiet"], a.timeout)
        if rc != 0:
            print("cage_quality: render %s: %s" % (c["case"], se.strip()[-200:]), file=sys.stderr)
            continue
        rel = os.path.relpath(png, os.path.dirname(os.path.abspath(a.results)))
        L.append("#### %s\n\n![%s](%s)\n" % (c["label"], c["case"], rel))
    replace_section(a.results, "cage_quality", "\n".join(L))
    print("cage_quality: wrote the section into " + a.results, file=sys.stderr)


if __name__ == "__main__":
    main()
