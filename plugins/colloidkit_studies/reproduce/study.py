"""The ``colloidkit reproduce`` driver: statics and yield stresses first, then the studies side by
side on one pool of workers, then the report and ``reproduce.json``.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from colloidkit import __version__
from colloidkit.io.files import write_json
from colloidkit_studies.reproduce.fig4 import flow_curves
from colloidkit_studies.reproduce.records import Report
from colloidkit_studies.reproduce.report import run_seconds, write_report
from colloidkit_studies.reproduce.settings import (
    ABLATION_STUDY,
    FIG4_STUDY,
    ROW_LATTICES,
    SYMMETRY_STUDY,
)
from colloidkit_studies.reproduce.studies import (
    ablation,
    static_table,
    symmetry_breaking,
    yield_stresses,
)
from colloidkit_studies.reproduce.tables import row_curves, table_rows


def reproduce(out: Path, quick: bool = False, workers: int | None = None,
              command: str = "colloidkit reproduce") -> Path:
    """Run every study, write ``out/report.md`` (+ figures and data) and return its path.

    After the statics and yield stresses (which the Fig. 4 stress curves need), the studies run
    concurrently, each in a thread feeding one shared pool of ``workers`` processes, so no
    worker idles while one study waits for its last run; their reports are merged in a fixed
    order.
    """
    from colloidkit.workflows.sweep import local_pool

    out = Path(out)
    t_wall = time.perf_counter()
    t_cpu = time.process_time()
    report = Report()
    seconds: dict[str, float] = {}

    def timed(study: str, fn, *args):
        t0 = time.perf_counter()
        value = fn(*args)
        seconds[study] = time.perf_counter() - t0
        return value

    timed("Table II statics", static_table, report)
    tau_sy = timed("static yield stresses", yield_stresses, report, out, quick)
    parts = {name: Report() for name in (FIG4_STUDY, ABLATION_STUDY, SYMMETRY_STUDY)}
    kinds = ROW_LATTICES[:1] if quick else ROW_LATTICES
    with local_pool(workers) as pool, ThreadPoolExecutor(len(parts) + len(kinds)) as threads:
        main = threads.submit(timed, FIG4_STUDY, flow_curves, parts[FIG4_STUDY], out, quick,
                              pool, tau_sy)
        others = [threads.submit(timed, name, fn, parts[name], out, quick, pool)
                  for name, fn in ((ABLATION_STUDY, ablation),
                                   (SYMMETRY_STUDY, symmetry_breaking))]
        rows = [threads.submit(timed, f"Tables III-V runs, {kind}", row_curves, out, quick,
                               pool, kind) for kind in kinds]
        critical = main.result()
        for job in others:
            job.result()
        computed = [job.result() for job in rows]
    for part in parts.values():
        report.extend(part)
    timed("Tables III-V report", table_rows, report, out, quick, computed, critical, tau_sy)
    report.study_seconds = list(seconds.items())
    children = os.times()
    report.cpu_seconds = (time.process_time() - t_cpu) + children.children_user \
        + children.children_system
    wall = time.perf_counter() - t_wall
    path = write_report(out, report, quick, command, wall)
    write_json(out / "reproduce.json", {
        "quick": quick, "command": command, "wall_time_s": wall,
        "cpu_time_s": report.cpu_seconds, "run_time_s": run_seconds(out),
        "study_wall_time_s": dict(report.study_seconds),
        "colloidkit_version": __version__,
        "rows": [{"section": c.section, "name": c.name, "computed": c.computed,
                  "paper": c.paper, "uncertainty": c.uncertainty, "rel_diff": c.rel_diff,
                  "note": c.note} for c in report.rows],
        "figures": [{"label": f.label, "path": os.path.relpath(f.path, out)}
                    for f in report.figures]})
    return path
