"""The project speaks of itself, as it is now.

* README.md, docs/*.md and the code narrate no numbered work periods and no issue numbers as
  history ("issue 5's targets"): a reader cannot place them.
  A measurement that belongs to an earlier state of the code names its commit or version;
  history is in CHANGELOG.md (by version) and ``git log``. The pytest fixture
  ``scope="session"`` and ``subprocess``'s ``start_new_session`` are not narration.
* Every ``colloidkit/...`` or ``plugins/...`` path and every dotted ``colloidkit.x.y``,
  ``colloidkit_builtin.x`` or ``colloidkit_studies.x`` name written in README.md and docs/*.md
  exists: a path as a file or folder under the repository, a dotted name as a module file or
  package, or as such a module followed by names its source text defines (``def``, ``class``,
  an assignment or an import). Nothing is imported.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
#: Where code and its comments live (tests are not scanned: their fixtures use "session").
CODE_DIRS = ("colloidkit", "plugins", "scripts", "benchmarks", "configs")
CODE_SUFFIXES = {".py", ".md", ".yaml", ".yml", ".toml", ".txt", ".cfg"}

#: The word for a work period, alone, plural or numbered, and an issue number ("issue 5",
#: "issues 3 and 4", "issue #12"). ``start_new_session`` does not match (no word boundary).
NARRATION = re.compile(r"\bsessions?\b|\bissues?\s*#?\d+", re.IGNORECASE)
#: Uses of the word that are not narration, removed from a line before it is searched.
NOT_NARRATION = re.compile(r"""scope\s*=\s*["']session["']""")

#: Module roots of the dotted names checked, and where their sources live.
MODULE_ROOTS = {
    "colloidkit": ROOT / "colloidkit",
    "colloidkit_builtin": ROOT / "plugins" / "colloidkit_builtin",
    "colloidkit_studies": ROOT / "plugins" / "colloidkit_studies",
}
PATH_NAME = re.compile(r"(?<![\w/.-])((?:plugins|colloidkit(?:_builtin|_studies)?)/[\w./-]*)")
DOTTED_NAME = re.compile(
    r"(?<![\w./-])((?:colloidkit_builtin|colloidkit_studies|colloidkit)(?:\.[A-Za-z_]\w*)+)")


def _code_files() -> list[Path]:
    files = []
    for folder in CODE_DIRS:
        for path in sorted((ROOT / folder).rglob("*")):
            if (path.is_file() and path.suffix in CODE_SUFFIXES
                    and "__pycache__" not in path.parts and ".egg-info" not in str(path)):
                files.append(path)
    return files


def narration(paths: list[Path], root: Path = ROOT) -> list[str]:
    """``file:line: text`` of every line that narrates numbered work periods or issue numbers."""
    out = []
    for path in paths:
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if NARRATION.search(NOT_NARRATION.sub("", line)):
                out.append(f"{path.relative_to(root)}:{number}: {line.strip()}")
    return out


def path_exists(name: str) -> bool:
    """A repository path as written (``colloidkit_builtin/...`` lives under ``plugins/``)."""
    name = name.rstrip(".,;:")
    if name.startswith(("colloidkit_builtin/", "colloidkit_studies/")):
        return (ROOT / "plugins" / name).exists()
    return (ROOT / name).exists()


def _module_source(base: Path, parts: list[str]) -> Path | None:
    """The source file of the module ``parts`` below ``base``, if it is one."""
    path = base.joinpath(*parts)
    if (path / "__init__.py").is_file():
        return path / "__init__.py"
    if path.with_suffix(".py").is_file():
        return path.with_suffix(".py")
    return None


def _defines(source: str, name: str) -> bool:
    n = re.escape(name)
    return re.search(
        rf"^[ \t]*(?:async[ \t]+)?(?:def|class)[ \t]+{n}\b"  # def name / class name
        rf"|^[ \t]*(?:self\.)?{n}[ \t]*(?::[^\n=]*)?="  # name = ..., name: T = ...
        rf"|^[ \t]*{n}[ \t]*:"  # a field: name: T
        rf"|^[ \t]*(?:from[ \t]+\S+[ \t]+)?import[ \t][^\n]*\b{n}\b"  # imported here
        rf"|^[ \t]*[\w, \t]*\b{n}\b[\w, \t]*="  # a, name = ...
        , source, re.MULTILINE) is not None


def module_name_exists(name: str) -> bool:
    """A dotted name as written: the longest prefix that is a module, then names it defines."""
    parts = name.rstrip(".").split(".")
    base = MODULE_ROOTS[parts[0]]
    for k in range(len(parts), 0, -1):
        source = _module_source(base, parts[1:k])
        if source is None:
            continue
        text = source.read_text(encoding="utf-8")
        return all(_defines(text, attr) for attr in parts[k:])
    return False


def _named(pattern: re.Pattern) -> list[tuple[str, str]]:
    """(``file:line``, name) of every match in README.md and docs/*.md."""
    out = []
    for path in DOCS:
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            out.extend((f"{path.relative_to(ROOT)}:{number}", m.group(1))
                       for m in pattern.finditer(line))
    return out


def test_docs_narrate_no_work_periods_or_issue_numbers():
    offenders = narration(DOCS)
    assert not offenders, ("name the commit or version instead, and move history to "
                           "CHANGELOG.md:\n" + "\n".join(offenders))


def test_code_narrates_no_work_periods_or_issue_numbers():
    offenders = narration(_code_files())
    assert not offenders, ("name the commit or version instead:\n" + "\n".join(offenders))


def test_every_path_the_docs_name_exists():
    missing = [f"{where}: {name}" for where, name in _named(PATH_NAME) if not path_exists(name)]
    assert not missing, "no such file or folder:\n" + "\n".join(missing)


def test_every_module_the_docs_name_exists():
    missing = [f"{where}: {name}" for where, name in _named(DOTTED_NAME)
               if not module_name_exists(name)]
    assert not missing, "no such module, or not defined in it:\n" + "\n".join(missing)


# The checkers themselves: each must refuse what it exists to refuse.

#: Probe lines; ``{P}`` stands for the period word (written as a placeholder so that this file
#: does not itself read as narration to a reader or a scanner).
PROBES = ["measured in {P} 5", "{P}: the block test", "the {P}-3 defaults", "(this {P})",
          "{P}s 2–3 reported", "against issue 5's targets", "issue #12"]
PERIOD = "".join(("ses", "sion"))


@pytest.mark.parametrize("line", [p.replace("{P}", PERIOD) for p in PROBES])
def test_narration_is_recognised(line, tmp_path):
    doc = tmp_path / "probe.md"
    doc.write_text(f"fine\n{line}\n", encoding="utf-8")
    assert narration([doc], root=tmp_path) == [f"probe.md:2: {line}"]


@pytest.mark.parametrize("line", [
    '@pytest.fixture(scope="session")', "subprocess.Popen(cmd, start_new_session=True)",
    "at commit 04faf23", "an issue with the kernel", "version 0.1.0",
])
def test_what_is_not_narration_passes(line):
    assert not NARRATION.search(NOT_NARRATION.sub("", line))


def test_module_names_resolve_by_file_and_source_text():
    assert module_name_exists("colloidkit.analysis.floquet")  # a module file
    assert module_name_exists("colloidkit.analysis")  # a package
    assert module_name_exists("colloidkit.geometry.tensors.BASIS")  # a name it defines
    assert module_name_exists("colloidkit_builtin.hydrodynamics.stokesian_kernels"
                              ".stress_resistance")
    assert not module_name_exists("colloidkit.floquet")  # the module before the layers
    assert not module_name_exists("colloidkit.geometry.tensors.NO_SUCH_NAME")
    assert not module_name_exists("colloidkit_studies.no_such_module")


def test_paths_resolve_under_the_repository_and_plugins():
    assert path_exists("colloidkit/analysis/floquet.py")
    assert path_exists("plugins/colloidkit_builtin/hydrodynamics/fused.py")
    assert path_exists("colloidkit_builtin/electrostatics/debye_huckel.py")
    assert path_exists("colloidkit/engine/")
    assert not path_exists("colloidkit/floquet.py")
