"""Shared by the stages (not a stage): the one config resolver.

Every stage's typed config is resolved the same way, later layers winning:

    defaults < preset < --config FILE < explicit flags < --set key=value

(`base`, for a resumed run: its stored config, sits right above the defaults). Nested mappings
merge key by key; flags that were not given (None) do not count; validation errors name the
field. A config file may extend another (`extends: base.yaml`): the base is read first."""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from hmimic.errors import ConfigError
from hmimic.io.artifacts import read_yaml_file

M = TypeVar("M", bound=BaseModel)
EXTENDS = "extends"  # a config file's key naming the file it varies (read first, then merged over)


def merge(dst: dict[str, Any], src: dict[str, Any]) -> dict[str, Any]:
    """Merge `src` into `dst` in place (nested mappings key by key); returns dst."""
    for k, v in src.items():
        if isinstance(v, dict) and isinstance(dst.get(k), dict):
            merge(dst[k], v)
        else:
            dst[k] = v
    return dst


def _given(flags: dict[str, Any]) -> dict[str, Any]:
    """The flags that were given: None values dropped, at any depth."""
    out = {}
    for k, v in flags.items():
        if isinstance(v, dict):
            v = _given(v)
        if v is not None and v != {}:
            out[k] = v
    return out


def read_config_file(path: Path, _chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    """A config file's fields. `extends: other.yaml` (relative to the file) reads that file
    first and merges this one over it, key by key: a variant names only what it changes."""
    if not path.is_file():
        raise ConfigError(f"{path}: config not found")
    raw = read_yaml_file(path, "config") or {}
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: expected a mapping of config fields")
    parent = raw.pop(EXTENDS, None)
    if parent is None:
        return raw
    if not isinstance(parent, str) or not parent:
        raise ConfigError(f"{path}: field {EXTENDS!r}: expected the path of a config file")
    base, chain = path.parent / parent, (*_chain, path.resolve())
    if not base.is_file():
        raise ConfigError(f"{path}: field {EXTENDS!r}: {base} not found")
    if base.resolve() in chain:
        raise ConfigError(f"{path}: field {EXTENDS!r}: {parent} extends this file again (a "
                          "cycle)")
    return merge(read_config_file(base, chain), raw)


def resolve(model: type[M], *, preset: dict[str, Any] | None = None,
            config_file: Path | None = None, flags: dict[str, Any] | None = None,
            sets: dict[str, Any] | None = None, base: dict[str, Any] | None = None,
            source: str = "config") -> M:
    """The resolved config (see the module docstring)."""
    data: dict[str, Any] = model().model_dump()
    for layer in (base, preset, read_config_file(config_file) if config_file else None,
                  _given(flags or {}), sets):
        merge(data, layer or {})
    try:
        return model.model_validate(data)
    except ValidationError as e:
        err = e.errors()[0]
        loc = ".".join(str(x) for x in err["loc"])
        where, msg = config_file or source, err["msg"]
        moved = getattr(model, "moved_field", None)
        if err["type"] == "extra_forbidden" and moved is not None and moved(loc):
            msg = f"now {moved(loc)!r} (the config is nested in sections)"
        raise ConfigError(f"{where}: field {loc!r}: {msg}") from None
