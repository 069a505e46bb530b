"""The ``gim`` command line (Typer): composes the Hydra config, validates, dispatches.

Every command takes Hydra-style ``key=value`` overrides.  Bad input of any
kind ends with one line on stderr and exit code 2, before anything is written.
"""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from gim.errors import UserError

app = typer.Typer(add_completion=False, no_args_is_help=True, help=__doc__.splitlines()[0])
envs_app = typer.Typer(no_args_is_help=True, help="The PyBullet robot envs: list them, look at a layout.")
skills_app = typer.Typer(no_args_is_help=True, help="Phase 1: the generic skills and their samplers.")
morl_app = typer.Typer(no_args_is_help=True, help="Phase 2: policy coverage sets on the scenarios.")
lifelong_app = typer.Typer(
    no_args_is_help=True, help="Beyond the paper: one robot in one world; a drift alarm starts phase 2 by itself."
)
app.add_typer(envs_app, name="envs")
app.add_typer(skills_app, name="skills")
app.add_typer(morl_app, name="morl")
app.add_typer(lifelong_app, name="lifelong")

Overrides = Annotated[list[str] | None, typer.Argument(help="Hydra overrides, key=value")]
Every = Annotated[int, typer.Option("--every", help="a clip frame every N control steps")]
Fps = Annotated[float, typer.Option("--fps", help="frames per second of the clip")]
Size = Annotated[int, typer.Option("--size", help="the clip's frame side in pixels (a multiple of 16)")]
Multirun = Annotated[bool, typer.Option("-m", "--multirun", help="sweep with Hydra multirun")]


def main() -> None:
    """Console entry point: a UserError becomes one line on stderr and exit code 2; SIGINT and SIGTERM one line
    saying where the run resumes from, and exit code 130 or 143."""
    import signal

    from gim.errors import Interrupted, check_interrupted, clear_interrupted, raise_interrupted

    clear_interrupted()
    signal.signal(signal.SIGINT, raise_interrupted)
    signal.signal(signal.SIGTERM, raise_interrupted)
    try:
        code = app(standalone_mode=False)
        check_interrupted()  # a signal swallowed anywhere the run loops do not look
    except Interrupted as exc:
        clear_interrupted()
        name = signal.Signals(exc.signum).name
        typer.echo(f"gim: interrupted by {name}; {exc.where or 'finished runs are kept'}", err=True)
        sys.exit(exc.exit_code)
    except UserError as exc:
        typer.echo(f"gim: error: {exc}", err=True)
        sys.exit(2)
    except SystemExit:
        raise
    except Exception as exc:  # a full disk; click's own usage errors
        import click

        from gim.errors import disk_full

        full = disk_full(exc)
        if full:  # the checkpoint the run wrote last is whole (each is a new folder, its pointer written atomically)
            typer.echo(f"gim: error: {full}; free space and run the same command again to resume", err=True)
            sys.exit(2)

        if isinstance(exc, click.exceptions.ClickException):
            typer.echo(f"gim: error: {exc.format_message()}", err=True)
            sys.exit(2)
        if isinstance(exc, click.exceptions.Abort):
            sys.exit(130)
        raise
    if isinstance(code, int) and code != 0:  # an Exit(code) Typer returned instead of raising
        sys.exit(code)


# the commands, one module per group (each imports what it runs inside its functions, so `gim --help` stays light)
from gim.cli import envs, morl, pipeline, skills  # noqa: E402, F401
