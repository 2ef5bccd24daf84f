"""Registers the study commands (``reproduce``, ``beyond``) through the public hook.

Importing this module is cheap: each command imports its study when it runs.
"""

from __future__ import annotations

from pathlib import Path

import click

from colloidkit.core.hookspecs import hookimpl

_OUT_HELP = "output directory (default: runs/{name} or runs/{name}-quick)"
_WORKERS = click.option("--workers", type=click.IntRange(min=1), default=None,
                        help="local processes (default: one per core)")


def _default_out(name: str, quick: bool, out_dir: str | None) -> Path:
    return Path(out_dir or (f"runs/{name}-quick" if quick else f"runs/{name}"))


@click.command()
@click.option("--quick", is_flag=True, help="reduced version (a few rates, phi = 0.33 only)")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help=_OUT_HELP.format(name="reproduce"))
@_WORKERS
def reproduce(quick: bool, out_dir: str | None, workers: int | None) -> None:
    """Regenerate the paper's tables and figures; write a report beside the paper's numbers."""
    from colloidkit_studies.reproduce import reproduce as run_reproduction

    out = _default_out("reproduce", quick, out_dir)
    command = "colloidkit reproduce" + (" --quick" if quick else "") + f" --out {out}"
    path = run_reproduction(out, quick=quick, workers=workers, command=command)
    click.echo(f"wrote {path}")


@click.command()
@click.option("--quick", is_flag=True,
              help="pipeline check: 3 angles, 4 rates, far-field hydrodynamics, few cycles")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help=_OUT_HELP.format(name="beyond"))
@_WORKERS
def beyond(quick: bool, out_dir: str | None, workers: int | None) -> None:
    """Orientation map, polycrystal bounds and stress hysteresis beyond the paper."""
    from colloidkit_studies.beyond import beyond as run_beyond

    out = _default_out("beyond", quick, out_dir)
    command = "colloidkit beyond" + (" --quick" if quick else "") + f" --out {out}"
    path = run_beyond(out, quick=quick, workers=workers, command=command,
                      progress=lambda msg: click.echo(msg, err=True))
    click.echo(f"wrote {path}")


@hookimpl
def colloidkit_register_commands(cli):
    cli.add_command(reproduce)
    cli.add_command(beyond)
