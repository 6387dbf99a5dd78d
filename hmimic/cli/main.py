"""The `hmimic` command: one typer app, one small module per subcommand."""

from __future__ import annotations

import os

# Without a display, render offscreen (EGL) rather than fail in GLFW; MuJoCo reads the variable
# when it is imported, so this comes before anything imports it. MUJOCO_GL set by the user wins.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY") and \
        not os.environ.get("WAYLAND_DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

import typer  # noqa: E402

from hmimic import __version__  # noqa: E402
from hmimic.cli import (  # noqa: E402
    bench,
    bind,
    card,
    data,
    deploy,
    evaluate,
    export,
    play,
    replay,
    retarget,
    robot,
    train,
)
from hmimic.cli._common import flag  # noqa: E402

app = typer.Typer(
    rich_markup_mode=None,  # plain help: square brackets ([default: ...], [h]) print as written
    name="hmimic",
    help="Humanoid locomotion by Wasserstein adversarial imitation of human motion capture.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
app.add_typer(data.app, name="data")
app.add_typer(robot.app, name="robot")
app.add_typer(bench.app, name="bench")
app.command("bind")(bind.bind)
app.command("retarget")(retarget.retarget)
app.command("replay")(replay.replay)
app.command("train")(train.train)
app.command("export")(export.export)
app.command("evaluate")(evaluate.evaluate)
app.command("deploy")(deploy.deploy)
app.command("play")(play.play)
app.command("card")(card.card)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"hmimic {__version__}")
        raise typer.Exit()


@app.callback()
def main(version: bool = flag(False, "--version", callback=_version, is_eager=True,
                                      help="Print the version and exit.")) -> None:
    """hmimic: bind -> retarget -> train -> evaluate."""


def run() -> None:
    """The console entry point: the app, with command-line mistakes (a value out of range, an
    unknown option) as one line naming the flag, exit code 2, like every other refusal
    (typer's own boxed message otherwise)."""
    import sys

    from typer.exceptions import Abort, TyperException

    try:
        rv = app(standalone_mode=False)
    except TyperException as e:
        if type(e).__name__ == "NoArgsIsHelpError":  # a bare group: its help, as typer shows
            e.show()  # type: ignore[attr-defined]
        else:
            print(f"error: {e.format_message()}", file=sys.stderr)
        sys.exit(e.exit_code)
    except Abort:
        print("aborted", file=sys.stderr)
        sys.exit(1)
    sys.exit(rv if isinstance(rv, int) else 0)


if __name__ == "__main__":
    run()
