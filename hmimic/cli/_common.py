"""Shared CLI plumbing: one-line errors with exit code 2, the console, data-dir option."""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable
from typing import Any, TypeVar

import typer
import yaml
from pydantic import ValidationError
from rich.console import Console

from hmimic.errors import ConfigError, HmimicError

# Tables are wider than 80 columns: when output is not a terminal (pipes, logs, CI) print
# them at 120 columns instead of rich's default 80, unless COLUMNS says otherwise.
_WIDTH = None if sys.stdout.isatty() or os.environ.get("COLUMNS") else 120
console = Console(highlight=False, width=_WIDTH)
err_console = Console(stderr=True, highlight=False)

F = TypeVar("F", bound=Callable[..., Any])


def user_errors(fn: F) -> F:
    """Turn HmimicError (and interrupted runs) into a one-line message and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except HmimicError as e:
            err_console.print(f"[bold red]error:[/] {e}", soft_wrap=True)
            raise typer.Exit(2) from None
        except ValidationError as e:
            first = e.errors()[0]
            field = ".".join(str(x) for x in first["loc"])
            err_console.print(f"[bold red]error:[/] invalid value for {field!r}: {first['msg']}",
                              soft_wrap=True)
            raise typer.Exit(2) from None
        except KeyboardInterrupt:
            err_console.print("[bold red]interrupted[/]")
            sys.exit(130)

    return wrapper  # type: ignore[return-value]


def flag(default: bool | None, *decls: str, **kw: Any) -> Any:
    """An on/off option: shown as `--x/--no-x` in the help, without a `<bool>` value column."""
    return typer.Option(default, *decls, metavar=" ", **kw)


SUMMARY_HELP = "Write the results as JSON (for scripts)"
DATA_DIR_HELP = "Data directory (default: $HMIMIC_DATA, ../shared/data if present, data/raw)"


def parse_overrides(sets: list[str] | None) -> dict:
    """--set key=value pairs (values parsed as YAML; dotted keys reach nested fields)."""
    out: dict = {}
    for s in sets or []:
        if "=" not in s:
            raise ConfigError(f"--set {s!r}: expected key=value")
        k, v = s.split("=", 1)
        *path, last = k.split(".")
        node = out
        for part in path:
            node = node.setdefault(part, {})
        node[last] = _yaml_value(v)
    return out


def _yaml_value(text: str) -> Any:
    """YAML, except that numbers YAML 1.1 reads as strings ("1e-5", no dot) become floats."""
    value = yaml.safe_load(text)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def one_robot(positional: str | None, option: str | None) -> str | None:
    """ROBOT given positionally and/or as --robot: they must agree."""
    if positional and option and positional != option:
        raise ConfigError(f"ROBOT {positional!r} and --robot {option!r} differ")
    return positional or option
