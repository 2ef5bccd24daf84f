"""The ``colloidkit`` command.

Exit status: 0 done; 2 invalid input (one message naming the field or file); 3 a run failed or
its outputs could not be written; 128 + the signal number when a sweep is stopped by SIGINT or
SIGTERM (its finished runs kept and tabulated). An unexpected exception is reported in one line
with status 3 (``COLLOIDKIT_TRACEBACK=1`` shows the traceback instead).
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import click

from colloidkit import __version__
from colloidkit.config import ConfigError, json_schema, load_config
from colloidkit.core.registry import PluginError, registry
from colloidkit.io.files import InconsistentRun, OutputError, jsonable, prepare_output_dir

EXIT_BAD_INPUT = 2
EXIT_RUN_FAILED = 3


def _fail(message: str, code: int = EXIT_BAD_INPUT) -> None:
    click.echo(f"error: {message}", err=True)
    sys.exit(code)


def _load(config_path: str, overrides: tuple[str, ...], check_models: bool = False):
    """The validated config, or exit 2 with the message; ``check_models`` also evaluates the
    models at the initial lattice (``properties.check_models``)."""
    from colloidkit.workflows.properties import ModelError
    from colloidkit.workflows.properties import check_models as check

    try:
        config = load_config(config_path, list(overrides))
        if check_models:
            check(config)
    except (ConfigError, PluginError, ModelError) as exc:
        _fail(str(exc))
    return config


workers_option = click.option("--workers", type=click.IntRange(min=1), default=None,
                              help="local processes (default: one per core)")


set_option = click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
                          help="override a config value (YAML), e.g. --set lattice.phi=0.2")


@click.group()
@click.version_option(__version__, prog_name="colloidkit")
def cli() -> None:
    """Sheared crystals of charged colloidal spheres: run, sweep, analyse."""


@cli.command()
@click.argument("config_path", metavar="CONFIG")
@set_option
@click.option("--out", "out_dir", type=click.Path(file_okay=False), help="output directory")
@click.option("--force", is_flag=True, help="overwrite existing outputs")
@click.option("--quiet", is_flag=True, help="no progress bar")
def run(config_path: str, overrides: tuple[str, ...], out_dir: str | None, force: bool,
        quiet: bool) -> None:
    """Run one configuration to steady state; write summary.json, timeseries.h5, config."""
    from tqdm import tqdm

    from colloidkit.workflows.run_store import FailedRun, run_to_dir

    config = _load(config_path, overrides, check_models=True)
    out = Path(out_dir or config.output.dir or Path("runs") / f"{Path(config_path).stem}-"
               f"{config.hash()}")
    try:
        prepare_output_dir(out, force)
    except OutputError as exc:
        _fail(str(exc))
    try:
        with tqdm(total=config.run.max_cycles, unit="cycle", disable=quiet or None,
                  desc=Path(config_path).stem, leave=False) as bar:
            s = run_to_dir(config, out, progress=lambda done, _total: bar.update(done - bar.n))
    except (FailedRun, OutputError) as exc:  # the bar is closed before the message
        _fail(str(exc), EXIT_RUN_FAILED)
    except ConfigError as exc:
        _fail(str(exc))
    click.echo(json.dumps({k: s[k] for k in ("shear_rate", "shear_stress", "viscosity", "steady",
                                             "flowing", "cycles", "wall_time_s")}))
    click.echo(f"wrote {out}")


@cli.command()
@click.argument("config_path", metavar="CONFIG")
@set_option
def validate(config_path: str, overrides: tuple[str, ...]) -> None:
    """Validate a config (and its models at the initial lattice); print it resolved, with its
    hash."""
    import yaml

    config = _load(config_path, overrides, check_models=True)
    click.echo(yaml.safe_dump(config.resolved(), sort_keys=False), nl=False)
    click.echo(f"# config_hash: {config.hash()}")


@cli.command()
def schema() -> None:
    """JSON Schema of a config, with every installed plugin's parameters."""
    click.echo(json.dumps(json_schema(), indent=2))


@cli.command()
@click.option("--json", "as_json", is_flag=True, help="machine-readable output")
def plugins(as_json: bool) -> None:
    """List installed models: kind, name and the package that provides them."""
    reg = registry()
    rows = [{"kind": kind, "name": name, "provider": entry.provider,
             "class": f"{entry.cls.__module__}.{entry.cls.__name__}"}
            for kind, models in reg.models.items() for name, entry in sorted(models.items())]
    broken = [{"provider": p, "error": e} for p, e in reg.broken.items()]
    conflicts = [{"kind": kind, "name": name, "providers": [e.provider for e in entries]}
                 for kind, names in reg.conflicts.items() for name, entries in names.items()]
    if as_json:
        click.echo(json.dumps({"models": rows, "broken": broken, "conflicts": conflicts},
                              indent=2))
        return
    for r in rows:
        click.echo(f"{r['kind']:<14} {r['name']:<18} {r['provider']}")
    for c in conflicts:
        click.echo(f"{'CONFLICT':<14} {c['name']:<18} {c['kind']} claimed by "
                   f"{' and '.join(c['providers'])}: unusable until one is removed")
    for b in broken:
        click.echo(f"{'BROKEN':<14} {b['provider']:<18} {b['error']}")


@cli.command()
@click.argument("config_path", metavar="CONFIG")
@set_option
@click.option("--yield-stress", "with_yield", is_flag=True,
              help="also find the static yield stress by bisection on controlled-stress runs")
@click.option("--rel-tol", default=2e-3, show_default=True, help="yield-stress bracket width")
@click.option("--json", "as_json", is_flag=True, help="print JSON")
def properties(config_path: str, overrides: tuple[str, ...], with_yield: bool, rel_tol: float,
               as_json: bool) -> None:
    """Static properties of the configured lattice (G0, V, n<xF>, R_TE, ...)."""
    from colloidkit.workflows.properties import static_properties, yield_stress

    config = _load(config_path, overrides, check_models=True)
    if with_yield and config.lattice.particle_count > 1:
        _fail("--yield-stress: the static yield stress is found by controlled-stress runs, "
              "which several particles per cell (lattice.cells, lattice.positions) do not have")
    t0 = time.perf_counter()
    props = static_properties(config)
    if with_yield:
        ys = yield_stress(config, rel_tol=rel_tol)
        props.update(yield_stress=ys.yield_stress, yield_stress_bracket=[ys.lower, ys.upper],
                     yield_stress_rel_tol=rel_tol, yield_stress_runs=ys.runs)
    props.update(wall_time_s=time.perf_counter() - t0, config_hash=config.hash(),
                 colloidkit_version=__version__)
    if as_json:  # NaN and inf are not JSON: null
        click.echo(json.dumps(jsonable(props), indent=2, allow_nan=False))
    else:
        for k, v in props.items():
            click.echo(f"{k}: {v}")


@cli.command()
@click.argument("sweep_path", metavar="SWEEP")
@workers_option
@click.option("--scheduler", default=None, metavar="tcp://HOST:PORT",
              help="run on an existing dask.distributed cluster")
def sweep(sweep_path: str, workers: int | None, scheduler: str | None) -> None:
    """Run a sweep (base config x axes) in parallel; resumable; writes results.csv.

    SIGINT (Ctrl-C) or SIGTERM stops the workers at once; results.csv then lists the finished
    runs and the exit status is 128 + the signal number."""
    from colloidkit.workflows.sweep import SweepError, SweepInterrupted, run_sweep

    t0 = time.perf_counter()
    try:
        table, results = run_sweep(sweep_path, workers=workers, scheduler=scheduler)
    except SweepInterrupted as exc:
        _fail(str(exc), 128 + exc.signum)
    except (ConfigError, PluginError) as exc:
        _fail(str(exc))
    except SweepError as exc:
        _fail(str(exc))
    failed = sum("failed" in r["summary"] for r in results)
    click.echo(f"{len(results)} runs ({failed} failed) in {time.perf_counter() - t0:.1f} s; "
               f"table: {table}")


@cli.command()
@click.argument("path", metavar="RUN_OR_SWEEP_DIR", type=click.Path(exists=True, file_okay=False))
def plot(path: str) -> None:
    """Make the figures that apply to a run or sweep directory (PNG + the data as CSV)."""
    from colloidkit.plots.figures import plot_directory

    try:
        figures = plot_directory(Path(path))
    except (ValueError, OSError) as exc:
        _fail(str(exc))
    for figure in figures:
        click.echo(f"wrote {figure}")


@cli.command()
@click.argument("run_dir", metavar="RUN_DIR", type=click.Path(exists=True, file_okay=False))
@click.option("--format", "fmt", type=click.Choice(["xyz", "gsd"]), default="xyz",
              show_default=True, help="extended XYZ, or GSD (HOOMD; needs colloidkit[gsd])")
@click.option("--block", type=click.IntRange(min=1), default=None,
              help="n: export an n x n x n block of cells [default: 3 for one particle per "
                   "cell, 1 (the cell itself) for a run with several]")
@click.option("--every", type=click.IntRange(min=1), default=10, show_default=True,
              help="keep every k-th stored step")
def export(run_dir: str, fmt: str, block: int | None, every: int) -> None:
    """Export the trajectory as extended XYZ (OVITO, ASE, VMD read it) or GSD: the lattice's
    block, or the particles of a run with several per cell, wrapped into the cell."""
    from colloidkit.io.export import MissingDependency, export_gsd, export_xyz

    if not (Path(run_dir) / "timeseries.h5").exists():
        _fail(f"{run_dir}: no timeseries.h5 (run with output.timeseries: true)")
    write = export_gsd if fmt == "gsd" else export_xyz
    try:
        path = write(Path(run_dir), block=block, every=every)
    except (InconsistentRun, MissingDependency, OSError) as exc:
        _fail(str(exc))
    click.echo(f"wrote {path}")


@cli.command()
@click.argument("config_path", metavar="CONFIG")
@set_option
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None)
@workers_option
@click.option("--window", type=click.IntRange(4), default=60, show_default=True,
              help="cycles of the fixed-window runs (the long reference runs 4x as many)")
def convergence(config_path: str, overrides: tuple[str, ...], out_dir: str | None,
                workers: int | None, window: int) -> None:
    """Work-precision study: error of the averages against run time for every numerical knob."""
    from colloidkit.workflows.convergence import study

    _load(config_path, overrides)
    out = Path(out_dir or Path("runs") / f"convergence-{Path(config_path).stem}")
    for name, path in study(config_path, out, workers=workers, overrides=list(overrides),
                            window=window).items():
        click.echo(f"{name}: {path}")


def _register_plugin_commands() -> None:
    """Let each plugin add its commands; one that raises is reported on stderr and skipped, so
    it cannot stop the other commands from working."""
    reg = registry()
    if reg.manager is None:
        return
    for impl in reg.manager.hook.colloidkit_register_commands.get_hookimpls():
        try:
            impl.function(cli=cli)
        except Exception as exc:  # noqa: BLE001 - a plugin may raise anything
            click.echo(f"warning: plugin {impl.plugin_name}: colloidkit_register_commands raised "
                       f"{type(exc).__name__}: {exc}; its commands are not available", err=True)


def main() -> None:
    """Entry point of the ``colloidkit`` console script: exit statuses as in the module
    docstring, never a traceback unless COLLOIDKIT_TRACEBACK=1."""
    try:
        _register_plugin_commands()
    except PluginError as exc:
        _fail(str(exc))
    try:
        cli()
    except Exception as exc:  # noqa: BLE001 - one line instead of a traceback
        if os.environ.get("COLLOIDKIT_TRACEBACK"):
            raise
        _fail(f"unexpected {type(exc).__name__}: {exc} (COLLOIDKIT_TRACEBACK=1 shows where)",
              EXIT_RUN_FAILED)
