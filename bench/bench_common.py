"""Helpers the bench scripts share: plain mesh I/O for the peers (OBJ/OFF) and the sections the
scripts write into docs/RESULTS.md (between `<!-- NAME:begin -->` and `<!-- NAME:end -->`)."""
import os, re

SECTION = re.compile(r"<!-- ([a-z_]+):begin -->.*?<!-- \1:end -->", re.S)


def read_mesh(path):
    """(vertices, faces) of an OBJ or OFF file; faces as 0-based index lists."""
    V, F = [], []
    if path.lower().endswith(".off"):
        toks = []
        with open(path) as f:
            for line in f:
                line = line.split("#", 1)[0].split()
                toks.extend(line)
        i = 0
        if toks[0].upper().endswith("OFF"):
            i = 1
        nv, nf = int(toks[i]), int(toks[i + 1])
        i += 3
        for _ in range(nv):
            V.append((float(toks[i]), float(toks[i + 1]), float(toks[i + 2])))
            i += 3
        for _ in range(nf):
            k = int(toks[i])
            F.append([int(t) for t in toks[i + 1:i + 1 + k]])
            i += 1 + k  # no per-face colours (none of the shared OFF files used here has them)
        return V, F
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                p = line.split()
                V.append((float(p[1]), float(p[2]), float(p[3])))
            elif line.startswith("f "):
                idx = []
                for t in line.split()[1:]:
                    j = int(t.split("/")[0])
                    idx.append(j - 1 if j > 0 else len(V) + j)
                F.append(idx)
    return V, F


def write_obj(path, V, F):
    """OBJ of vertices and 0-based faces, written atomically."""
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("".join("v %.9g %.9g %.9g\n" % v for v in V))
        f.write("".join("f " + " ".join(str(i + 1) for i in face) + "\n" for face in F))
    os.replace(tmp, path)


def marked_sections(text):
    """The marked sections of a markdown text, in order, each with its markers."""
    return [m.group(0) for m in SECTION.finditer(text)]


def replace_section(path, name, body):
    """Writes `body` as section NAME of the markdown file at path (replaced where present, else
    appended), atomically."""
    block = "<!-- %s:begin -->\n%s\n<!-- %s:end -->" % (name, body, name)
    old = open(path).read() if os.path.exists(path) else ""
    pat = re.compile(r"<!-- %s:begin -->.*?<!-- %s:end -->" % (name, name), re.S)
    new = pat.sub(lambda _: block, old) if pat.search(old) else old.rstrip("\n") + "\n\n" + block + "\n"
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(new)
    os.replace(tmp, path)
