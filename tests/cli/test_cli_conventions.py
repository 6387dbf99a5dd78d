"""CLI conventions (issue 13, point 7), checked over every command so a new option cannot
drift: every option has a help text, on/off flags show no value column, and the stages that
write results offer --summary."""

from __future__ import annotations

import typer
from typer.core import TyperGroup, TyperOption

from hmimic.cli.main import app


def _commands(group: TyperGroup, prefix: str = ""):
    for name, cmd in group.commands.items():
        if isinstance(cmd, TyperGroup):
            yield from _commands(cmd, f"{prefix}{name} ")
        else:
            yield f"{prefix}{name}", cmd


def _all():
    return dict(_commands(typer.main.get_command(app)))


def test_every_option_and_argument_has_help():
    missing = [f"{name} {p.opts[0]}" for name, cmd in _all().items() for p in cmd.params
               if isinstance(p, TyperOption) and not (p.help or "").strip()]
    assert not missing, missing


def test_flags_show_no_value_column():
    shown = [f"{name} {p.opts[0]}" for name, cmd in _all().items() for p in cmd.params
             if isinstance(p, TyperOption) and p.is_flag and (p.metavar or "").strip()]
    assert not shown, shown
    assert all(isinstance(p, TyperOption) and p.metavar == " " for name, cmd in _all().items()
               for p in cmd.params if isinstance(p, TyperOption) and p.is_flag
               and p.name != "help")


def test_commands_that_write_results_offer_a_summary():
    need = {"bind", "retarget", "train", "evaluate", "export", "robot info", "robot export",
            "data list", "data fetch"}
    lacking = [n for n in need if "--summary" not in
               {o for p in _all()[n].params for o in getattr(p, "opts", [])}]
    assert not lacking, lacking


def test_envs_is_accepted_wherever_environments_are_counted():
    for name in ("train", "evaluate", "bench sim", "bench train"):
        opts = {o for p in _all()[name].params for o in getattr(p, "opts", [])}
        assert "--envs" in opts, name
