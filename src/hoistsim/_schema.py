"""Case-file keys declared where they are defined.

A settings dataclass declares each field with :func:`key` (its unit, a one-line
meaning and how a case file spells its type); :func:`keys_of` reads those
declarations back.  The TOML schema, the defaults, the case-file documentation and
the CLI option help all come from them, so that a key is described once.  A table with
kinds (``[[loads]]``, ``[excitation]``, ``[motion]``) has a registry :class:`Kinds` of
classes, each declaring its own keys so.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import MISSING, dataclass
from typing import Any

from .errors import HoistsimError, ParameterError


class _Required:
    """The default of a key that has none (the case file must give it)."""

    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED = _Required()

__all__ = [
    "Kinds", "Live", "REQUIRED", "KeySpec", "key", "keys_of", "out_of_range", "check_ranges",
    "NUMBER", "INTEGER", "STRING", "NUMBERS", "TABLE", "INTEGER_OR_AUTO", "NUMBER_OR_LIST",
    "BOOLEAN",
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
    bounds : (float, float) or None
        The physical range of a numeric key (:func:`out_of_range`): with ``lo > 0``, the
        positive values it may take (zero and below are left to the key's own "must be
        positive"); with ``lo <= 0``, every value it may take.
    why : str
        What the range is (the refusal says it: "any hoist's rope, 1e-3 to 1e3 kg/m").
    """

    name: str
    kind: str
    unit: str = ""
    help: str = ""
    default: Any = REQUIRED
    choices: tuple[str, ...] = ()
    bounds: tuple[float, float] | None = None
    why: str = ""

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def describe(self) -> str:
        """``meaning [unit] (default …)`` for help texts and the documentation."""
        unit = f" [{self.unit}]" if self.unit else ""
        if self.choices:
            unit += " (" + " or ".join(f'"{c}"' for c in self.choices) + ")"
        if self.bounds is not None:
            lo, hi = self.bounds
            unit += f" (at most {hi:g})" if lo <= 0 and lo == -hi else \
                f" ({lo:g} to {hi:g})"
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
        choices: tuple[str, ...] = (), case: bool = True, need: bool = False,
        bounds: tuple[float, float] | None = None, why: str = "") -> Any:
    """A dataclass field that is also a case-file key (``case=False``: Python only;
    ``need=True``: a case file must give it, though Python has a default; ``bounds`` and
    ``why``: its physical range, :class:`KeySpec`)."""
    meta = {"kind": kind, "unit": unit, "help": help, "choices": choices, "case": case,
            "need": need, "bounds": bounds, "why": why}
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
        default = REQUIRED if f.default is MISSING or meta.get("need") else f.default
        out[f.name] = KeySpec(f.name, meta["kind"], meta["unit"], meta["help"], default,
                              tuple(meta["choices"]), meta.get("bounds"), meta.get("why", ""))
    return out


def out_of_range(name: str, value, spec: KeySpec) -> str | None:
    """The refusal of a number ``value`` of the key ``name`` outside ``spec.bounds``, or
    None (a list is checked item by item: ``name[k]``)."""
    if spec.bounds is None or value is None or isinstance(value, str | bool):
        return None
    if isinstance(value, list | tuple):
        for k, item in enumerate(value):
            refusal = out_of_range(f"{name}[{k}]", item, spec)
            if refusal:
                return refusal
        return None
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        return None
    lo, hi = spec.bounds
    if x != x:  # NaN: the key's own "must be a finite number" says it
        return None
    if (lo > 0 and 0 < x < lo) or (lo <= 0 and x < lo) or x > hi:
        u = f" {spec.unit}" if spec.unit else ""
        shown = f"{x:g}"
        span = f"-{hi:g} to {hi:g}" if lo == -hi else f"{lo:g} to {hi:g}"
        why = f", {spec.why}" if spec.why else ""
        return (f"`{name}` = {shown}{u} is outside {span}{u}{why}; check the value and its "
                "units")
    return None


def check_ranges(obj, table: str) -> None:
    """Refuse any key of the dataclass ``obj`` outside its declared range, named
    ``table.key`` (the same message as the case file's)."""
    for name, spec in keys_of(type(obj)).items():
        refusal = out_of_range(f"{table}.{name}", getattr(obj, name, None), spec)
        if refusal:
            raise ParameterError(refusal)


class Live(Mapping):
    """A read-only mapping read at each use (what a registry holds by then): ``names()``
    gives its keys, ``value(name)`` the value of one."""

    def __init__(self, names, value) -> None:
        self._names, self._value = names, value

    def __getitem__(self, name):
        if name not in self._names():
            raise KeyError(name)
        return self._value(name)

    def __iter__(self):
        return iter(self._names())

    def __len__(self) -> int:
        return len(self._names())

    def __repr__(self) -> str:
        return repr(dict(self))


class Kinds(dict):
    """The kinds of one case-file table, name -> class (like scipy's ``METHODS``), and the keys
    they declare with :func:`key`, merged into :attr:`schema` (kept in step with the dict):
    the selector (``kind``, ``profile``), the keys several kinds take, then the others, as
    their first kind declares them (help prefixed with the kinds that take them if
    ``tagged``).  A kind has a ``kind`` name and a classmethod ``from_case(keys, *context)``.
    """

    def __init__(self, table: str, selector: str, help: str, *, tagged: bool = True,
                 default: str | None = None) -> None:
        super().__init__()
        self.table, self.selector, self.help = table, selector, help
        self.tagged, self.default = tagged, default
        self.schema: dict[str, KeySpec] = {}
        self._merge()

    def register(self, cls):
        """Add the kind ``cls`` (a class decorator)."""
        self[cls.kind] = cls
        return cls

    def __setitem__(self, name, cls) -> None:
        super().__setitem__(name, cls)
        self._merge()

    def __delitem__(self, name) -> None:
        super().__delitem__(name)
        self._merge()

    @staticmethod
    def keys_of(cls) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """(the keys a kind needs, the keys it may take besides), in declaration order."""
        keys = keys_of(cls)
        return (tuple(k for k, s in keys.items() if s.required),
                tuple(k for k, s in keys.items() if not s.required))

    def _merge(self) -> None:
        users: dict[str, list[str]] = {}
        first: dict[str, KeySpec] = {}
        for name, cls in self.items():
            keys = keys_of(cls)
            for k in sum(self.keys_of(cls), ()):
                spec = first.setdefault(k, keys[k])
                if (spec.kind, spec.unit) != (keys[k].kind, keys[k].unit):
                    raise TypeError(f"`{self.table}.{k}` of {name}: one key, one type and unit")
                users.setdefault(k, []).append(name)
        self.schema.clear()
        self.schema[self.selector] = KeySpec(self.selector, STRING, help=self.help,
                                             choices=tuple(self))
        for k in sorted(first, key=lambda k: len(users[k]) < 2):  # shared keys first
            s = first[k]
            self.schema[k] = dataclasses.replace(
                s, help=f"{', '.join(users[k])}: {s.help}" if self.tagged else s.help,
                default=None if s.required else s.default)

    def kind_of(self, table: str, body: dict):
        """The class of the kind ``body`` names, after checking its keys against it: a
        ParameterError names the key of an unknown kind, a missing one or an unused one."""
        kind, selector = body.get(self.selector, self.default), self.selector
        if kind not in self:
            raise ParameterError(f"`{table}.{selector}` = {kind!r} is not known; use one of "
                                 + ", ".join(f'"{k}"' for k in self))
        needs, may = self.keys_of(self[kind])
        for name in needs:
            if name not in body:
                raise ParameterError(f"`{table}.{name}` is missing; {selector} = \"{kind}\" "
                                     "needs it")
        for name in body:
            if name != selector and name not in needs + may:
                raise ParameterError(
                    f"`{table}.{name}` is not used by {selector} = \"{kind}\"; remove it"
                    + (f" (that {selector} takes {', '.join(needs + may)})" if needs + may
                       else ""))
        return self[kind]

    def build(self, body: dict, *context, name: str | None = None):
        """What the table ``body`` (keys type-checked) describes, by its kind's ``from_case``;
        a refusal names the table as ``name`` (``loads[2]``)."""
        name = name or self.table
        cls = self.kind_of(name, body)
        try:
            return cls.from_case({k: v for k, v in body.items() if k != self.selector},
                                 *context)
        except HoistsimError as err:  # a refusal, or a fault of the machine reading a file
            if name == self.table or not isinstance(err, ParameterError | OSError):
                raise
            raise type(err)(str(err).replace(f"`{self.table}.", f"`{name}.")) from None
