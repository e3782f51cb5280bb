"""Case-file keys declared where they are defined.

A settings dataclass declares each field with :func:`key` (its unit, a one-line
meaning and how a case file spells its type); :func:`keys_of` reads those
declarations back.  The TOML schema, the defaults, the case-file documentation and
the CLI option help all come from them, so that a key is described once.
"""

from __future__ import annotations

import dataclasses
from dataclasses import MISSING, dataclass
from typing import Any


class _Required:
    """The default of a key that has none (the case file must give it)."""

    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED = _Required()

__all__ = [
    "kind_builder", "REQUIRED", "KeySpec", "key", "keys_of", "NUMBER", "INTEGER", "STRING",
    "NUMBERS", "TABLE", "INTEGER_OR_AUTO",
    "NUMBER_OR_LIST", "BOOLEAN",
]

NUMBER = "number"
INTEGER = "integer"
INTEGER_OR_AUTO = "integer or \"auto\""
NUMBER_OR_LIST = "number or list of numbers"
BOOLEAN = "boolean"
STRING = "string"
NUMBERS = "list of numbers"
TABLE = "number or CSV file"  # a number, or the name of a CSV of depth, value


@dataclass(frozen=True)
class KeySpec:
    """One case-file key.

    Attributes
    ----------
    name : str
        The key as written in the case file.
    kind : str
        How a case file spells it: number, integer, string, list of numbers.
    unit : str
        SI unit ("" for dimensionless or text).
    help : str
        What it means, one line.
    default : object
        The default (``REQUIRED`` when the key has none).
    choices : tuple of str
        The values a string key may take (empty: any).
    """

    name: str
    kind: str
    unit: str = ""
    help: str = ""
    default: Any = REQUIRED
    choices: tuple[str, ...] = ()

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def describe(self) -> str:
        """``meaning [unit] (default …)`` for help texts and the documentation."""
        unit = f" [{self.unit}]" if self.unit else ""
        if self.choices:
            unit += " (" + " or ".join(f'"{c}"' for c in self.choices) + ")"
        if self.default is REQUIRED:
            return f"{self.help}{unit}; required"
        if self.default is None:
            return f"{self.help}{unit}"
        return f"{self.help}{unit}; default {toml_value(self.default)}"


def toml_value(value) -> str:
    """``value`` as a case file writes it (``"text"``, ``[30.0]``, ``0.25``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple | list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return repr(value)


def key(default: Any = MISSING, *, kind: str, unit: str = "", help: str = "",
        choices: tuple[str, ...] = (), case: bool = True) -> Any:
    """A dataclass field that is also a case-file key (``case=False``: Python only)."""
    meta = {"kind": kind, "unit": unit, "help": help, "choices": choices, "case": case}
    if isinstance(default, list | dict | set):
        raise TypeError("use a tuple for a sequence default")
    return dataclasses.field(default=default, metadata=meta)


def keys_of(cls) -> dict[str, KeySpec]:
    """The case-file keys of a dataclass declared with :func:`key`, in field order."""
    out = {}
    for f in dataclasses.fields(cls):
        meta = f.metadata
        if "kind" not in meta or not meta.get("case", True):
            continue
        default = REQUIRED if f.default is MISSING else f.default
        out[f.name] = KeySpec(f.name, meta["kind"], meta["unit"], meta["help"], default,
                              tuple(meta["choices"]))
    return out


def kind_builder(table: str, selector: str, body: dict, kinds: dict, default=None):
    """The builder of the kind a table names, after checking its keys against that kind.

    ``kinds`` maps each kind to ``(keys it needs, keys it may take besides, builder)``;
    ``selector`` is the key that names the kind (``profile``, ``kind``).  Raises a
    ParameterError naming the key when the kind is unknown, lacks a key it needs or is given
    one it does not use.
    """
    from .errors import ParameterError

    kind = body.get(selector, default)
    if kind not in kinds:
        raise ParameterError(f"`{table}.{selector}` = {kind!r} is not known; use one of "
                             + ", ".join(f'"{k}"' for k in kinds))
    needs, may, build = kinds[kind]
    for name in needs:
        if name not in body:
            raise ParameterError(f"`{table}.{name}` is missing; {selector} = \"{kind}\" "
                                 "needs it")
    for name in body:
        if name != selector and name not in needs + may:
            raise ParameterError(
                f"`{table}.{name}` is not used by {selector} = \"{kind}\"; remove it"
                + (f" (that {selector} takes {', '.join(needs + may)})" if needs + may else "")
            )
    return build
