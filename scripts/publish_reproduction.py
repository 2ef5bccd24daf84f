"""Publish a full ``colloidkit reproduce`` run into docs/: the summary page, the report body, its
figures (PNG and the CSV behind each) and reproduce.json.

    python scripts/publish_reproduction.py docs/reproduction_run docs/reproduction_summary.md

writes docs/reproduction.md = the summary page + the run's report.md (figure links pointing
into docs/img/reproduction/), replaces docs/img/reproduction/ with the report's figures, and
copies reproduce.json to docs/reproduction.json. CSVs above MAX_CSV_BYTES (per-step run data)
are left in the run directory, which the command regenerates.
"""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"
IMAGES = DOCS / "img" / "reproduction"
LINK = re.compile(r"!\[([^\]]*)\]\(([^)]+)\)")
#: Larger CSVs (the per-step data of run figures) stay in the run directory.
MAX_CSV_BYTES = 300_000


def publish(run_dir: Path, summary: Path) -> None:
    report = (run_dir / "report.md").read_text()
    if IMAGES.exists():
        shutil.rmtree(IMAGES)
    IMAGES.mkdir(parents=True)

    def relink(match: re.Match) -> str:
        source = run_dir / match.group(2)
        name = match.group(2).replace("/", "_")
        shutil.copy2(source, IMAGES / name)
        data = source.with_suffix(".csv")
        if data.exists() and data.stat().st_size <= MAX_CSV_BYTES:
            shutil.copy2(data, IMAGES / Path(name).with_suffix(".csv"))
        return f"![{match.group(1)}](img/reproduction/{name})"

    body = LINK.sub(relink, report)
    body = body.split("\n", 1)[1]  # the report's own title; the summary page has one
    (DOCS / "reproduction.md").write_text(summary.read_text().rstrip() + "\n\n" + body)
    shutil.copy2(run_dir / "reproduce.json", DOCS / "reproduction.json")


if __name__ == "__main__":
    publish(Path(sys.argv[1]), Path(sys.argv[2]))
