#!/usr/bin/env python3
"""docs/python.md's "Large parts" table: the 10M-triangle sheet of
docs/scaling.md read, planned (1000 x 1000 grid, defaults) and certified from
Python, with the mesh given to each stage or one Cell for both. Each way runs
in a child process of its own, so each peak is its own; run it once more under
GLIBC_TUNABLES=glibc.malloc.hugetlb=1 for the huge-page row.

Run: PYTHONPATH=build/python /usr/bin/python3 bench/python_large_part.py [SHEET.ply]
(the sheet is made by scripts/large-sheet 2238 when it does not exist).
"""

import os
import resource
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PLAN = {"approaches": [{"origin": [0, 0, 1], "look_at": [0, 0, 0], "up": [0, 1, 0],
                        "size": [1.9, 1.9], "resolution": [1000, 1000]}]}


def one_run(sheet, way):
    import nde5d
    t = [time.perf_counter()]

    def lap():
        t.append(time.perf_counter())
        return t[-1] - t[-2]

    mesh = nde5d.read_mesh(sheet)
    times = {"read": lap()}
    part = mesh
    if way == "cell":
        part = nde5d.Cell(mesh)
        times["cell"] = lap()
    path = nde5d.plan(part, PLAN)
    times["plan"] = lap()
    certificate = nde5d.check(path, part)
    times["check"] = lap()
    for a in (path.positions, path.quaternions, path.normals, path.kinds, path.rows,
              path.segments):
        a.sum()  # touched, so the arrays exist
    times["arrays"] = lap()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    cells = " | ".join(f"{times[k]:.2f} s" if k in times else "—"
                       for k in ("read", "cell", "plan", "check", "arrays"))
    print(f"| {way} | {cells} | {t[-1] - t[0]:.1f} s | {peak:.2f} GiB | "
          f"{len(path):,} waypoints, coverage {path.report['coverage']['fraction']:.3f}, "
          f"{certificate!r} |", flush=True)


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "--one":
        one_run(sys.argv[2], sys.argv[3])
        return
    sheet = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "sheet10m.ply")
    if not os.path.exists(sheet):
        subprocess.run([os.path.join(ROOT, "scripts", "large-sheet"), "2238", sheet], check=True)
    tunables = os.environ.get("GLIBC_TUNABLES", "none")
    print(f"== {os.cpu_count()} cores; {sheet}; GLIBC_TUNABLES={tunables}")
    print("| given | read | cell | plan | check | arrays | total | peak | |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---|", flush=True)
    for way in ("mesh", "cell"):
        subprocess.run([sys.executable, __file__, "--one", sheet, way], check=True)


if __name__ == "__main__":
    main()
