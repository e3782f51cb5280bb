"""TOML case files: the contract between a hoist engineer and hoistsim.

A case file has the tables ``[system]``, ``[motion]``, ``[excitation]``,
``[solver]``, ``[output]``, optionally ``[initial]``, ``[guides]`` (a layout of guide
ropes), ``[shaft]`` (the clearances) and any number of ``[[loads]]``
(an array of tables, one lateral load each; see ``examples/paper.toml``
and docs/case-file.md, generated from :data:`SCHEMA`).  Every key is declared once,
beside the class it configures (:class:`~hoistsim.model.hoist.Hoist`, each kind of motion
profile, excitation and load in its registry, :class:`~hoistsim.solvers.settings.SolverSettings`,
:class:`~hoistsim.analysis.case.OutputSettings`,
:class:`~hoistsim.model.initial.InitialState`); this module only reads TOML,
checks types against those declarations and hands each table to its class, which
validates itself.  Every error is a :class:`~hoistsim.errors.CaseFileError` whose
message names the key, the value and the fix — the same message as the same value
given from Python.
"""

from __future__ import annotations

import copy
import functools
import math
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path

from .._schema import (
    BOOLEAN,
    INTEGER,
    INTEGER_OR_AUTO,
    NUMBER,
    NUMBER_OR_LIST,
    NUMBERS,
    STRING,
    TABLE,
    KeySpec,
    Live,
    keys_of,
    out_of_range,
)
from ..analysis.case import Case, CaseKey, OutputSettings
from ..errors import CaseFileError, EnvironmentFault, ParameterError, fault_text
from ..model.excitation import EXCITATIONS, check_sines
from ..model.guides import GuideLayout
from ..model.hoist import Hoist
from ..model.initial import InitialState
from ..model.load_protocol import CONVEYANCE
from ..model.loads import LOADS, build_loads
from ..model.pair import Partner, PartnerKeys
from ..model.profiles import PROFILES
from ..model.shaft import Shaft, build_shaft
from ..solvers.settings import SolverSettings

__all__ = ["SCHEMA", "load_case", "case_from_dict", "schema_markdown", "solvers_markdown",
           "update_docs"]

_TABLES = {
    "system": keys_of(Hoist),
    "guides": keys_of(GuideLayout),
    "motion": PROFILES.schema,
    "excitation": EXCITATIONS.schema,
    "solver": SolverSettings.keys,
    "output": keys_of(OutputSettings),
    "initial": keys_of(InitialState),
    "loads": LOADS.schema,
    "shaft": keys_of(Shaft),
    "partner": keys_of(PartnerKeys),
}
#: table -> key -> its declaration; the case file's whole vocabulary (a table given as
#: a function is read at each use: ``[solver]``, the keys of every solver registered by then)
SCHEMA: Mapping[str, dict[str, KeySpec]] = Live(
    lambda: _TABLES, lambda t: _TABLES[t]() if callable(_TABLES[t]) else _TABLES[t])
#: the type of ``partner.guides``: a sub-table of the keys of ``[guides]``
_GUIDES_TABLE = "table of [guides] keys"
#: the tables a case file writes as an array of tables, ``[[name]]``
_ARRAYS = ("loads",)
_MAX_LOADS = 64
_REQUIRED_TABLES = ("system", "motion")
_MAX_CASE_FILE = 1 << 20  # 1 MiB: a case file is a few hundred bytes


def load_case(path: str | Path, *, solver: dict | None = None) -> Case:
    """Read and validate a TOML case file.

    ``solver``: ``[solver]`` keys that take the place of the file's (the command line's
    options), merged before anything is validated.

    Raises
    ------
    CaseFileError
        If the file is missing, malformed or describes an impossible hoist; the
        message names the key, the value and the fix.
    """
    path = Path(path)
    text = _read_text(path)
    try:
        data = tomllib.loads(text)
    except RecursionError:
        raise CaseFileError(f"case file {str(path)!r} nests tables or arrays too deeply to be a "
                            "case file; see examples/paper.toml") from None
    except tomllib.TOMLDecodeError as err:
        raise CaseFileError(
            f"case file {str(path)!r} is not valid TOML ({err}); check the quoting and the "
            "[table] headers near that line"
        ) from None
    return case_from_dict(data, base=path.parent, path=path, solver=solver)


def _read_text(path: Path) -> str:
    import stat

    try:
        st = path.stat()
    except FileNotFoundError:
        raise CaseFileError(f"case file {str(path)!r} does not exist") from None
    except OSError as err:
        raise EnvironmentFault(fault_text(err, f"reading the case file {str(path)!r}")
                               + "; nothing was run") from None
    if not stat.S_ISREG(st.st_mode):
        raise CaseFileError(f"case file {str(path)!r} is not a regular file; give the path of "
                            "a .toml file")
    if st.st_size > _MAX_CASE_FILE:
        raise CaseFileError(f"case file {str(path)!r} is {st.st_size} bytes; a case file is "
                            f"a small TOML text (at most {_MAX_CASE_FILE} bytes)")
    try:
        return path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise CaseFileError(f"case file {str(path)!r} is not UTF-8 text; save it as UTF-8 "
                            "TOML") from None
    except OSError as err:
        raise EnvironmentFault(fault_text(err, f"reading the case file {str(path)!r}")
                               + "; nothing was run") from None


def case_from_dict(data: dict, *, base: Path | None = None, path: Path | None = None,
                   solver: dict | None = None) -> Case:
    """Validate a parsed case (``dict`` of tables) and build a :class:`Case`.

    ``solver``: ``[solver]`` keys in place of the table's, merged before validation.

    From Python, numpy scalars and arrays and tuples are taken as the numbers and lists a
    TOML file would hold (``np.int64(530)``, ``np.float32(0.3)``, ``np.array([10.0])``)."""
    data = _plain(data)
    check_schema(data)
    _check_sines(data.get("excitation"))
    try:
        guides = data.get("guides")
        hoist = Hoist(**data["system"],
                      guides=None if guides is None else GuideLayout(**_tuples(guides)))
        motion = PROFILES.build(data["motion"], hoist, base)
        excitation = EXCITATIONS.build(data.get("excitation", {"kind": "none"}), base)
        settings = SolverSettings(**(data.get("solver", {}) | (solver or {})))
        output = OutputSettings(**_tuples(data.get("output", {})))
        initial = InitialState(**data.get("initial", {}))
        loads = build_loads(data.get("loads", ()), base)
        shaft = build_shaft(data.get("shaft"), base)
        partner = _partner(data, hoist, motion)
        return Case(hoist=hoist, motion=motion, excitation=excitation, solver=settings,
                    output=output, initial=initial, loads=loads, shaft=shaft,
                    partner=partner, source=data,
                    path=path, keys=functools.partial(_case_key, data, base, path, solver))
    except CaseFileError:
        raise
    except ParameterError as err:
        raise CaseFileError(str(err)) from None


def _partner(data: dict, hoist: Hoist, motion) -> Partner | None:
    """The ``[partner]`` table as a :class:`~hoistsim.model.pair.Partner`: every key it does
    not give is the first conveyance's (its ``[partner.guides]`` over ``[guides]``)."""
    body = data.get("partner")
    if body is None:
        return None
    system = dict(data["system"])
    for name in ("m1", "rho1"):
        if body.get(name) is not None:
            system[name] = body[name]
    own = dict(body.get("guides") or {})
    guides = dict(data.get("guides") or {})
    for name in ("T0", "rho2"):
        if name in own:
            system.pop(name, None)
    guides.update(own)
    try:
        partner_hoist = Hoist(**system,
                              guides=GuideLayout(**_tuples(guides)) if guides else None)
    except ParameterError as err:
        text = str(err)
        for name in ("m1", "rho1"):
            if body.get(name) is not None:
                text = text.replace(f"`system.{name}`", f"`partner.{name}`")
        if own:
            text = text.replace("`guides.", "`partner.guides.")
        raise ParameterError(text) from None
    S = body.get("travel_sum")
    if S is None:  # the ends as the case file gives them (a profile's l_end is computed)
        m = data["motion"]
        ends = (m.get("l_start"), m.get("l_end"))
        S = (float(ends[0] + ends[1]) if all(isinstance(e, int | float) for e in ends)
             else float(motion.l_start + motion.l_end))
    return Partner(hoist=partner_hoist, travel_sum=S,
                   height=hoist.height if body.get("height") is None else body["height"],
                   kind=body.get("kind", "conveyance"), excited=body.get("excited", False))


# ----------------------------------------------------------------------------
# addressing one value of a case file: ``table.name`` or ``table[index].name``
#: ``table.name`` or, in an array of tables, ``table[index].name``
_KEY = re.compile(r"(?P<table>[A-Za-z_]\w*)(?:\[(?P<index>\d{1,6})\])?\.(?P<name>\w+)")
_VARY = "`--vary` key"


def _address(key: str, who: str = _VARY) -> tuple[str, int | None, str]:
    """``(table, index, name)`` of a key (index None: not in an array); ``who`` names where
    the key was given in a refusal (the sweep's ``--vary``, design's ``key``)."""
    m = _KEY.fullmatch(key)
    if m is None or m["table"] not in SCHEMA or m["name"] not in SCHEMA[m["table"]]:
        known = ", ".join(f"{t}[0].{k}" if t in _ARRAYS else f"{t}.{k}"
                          for t, keys in SCHEMA.items() for k in keys)
        raise ParameterError(f"{who} {key!r} is not a case-file key; known keys: {known}")
    return m["table"], None if m["index"] is None else int(m["index"]), m["name"]


def check_keys(case_data: Mapping, keys, who: str = _VARY) -> None:
    """Raise a ParameterError for a key that does not address one value of the case (an
    index past its array of tables)."""
    for key in keys:
        table, index, _ = _address(key, who)
        if index is None:
            continue
        items = case_data.get(table)
        n = len(items) if isinstance(items, list) else 0
        if n == 0:
            raise ParameterError(f"{who} {key!r}: the case has no [[{table}]]; add one "
                                 "to the case file, or vary another key")
        if index >= n:
            have = f"{table}[0]" if n == 1 else f"{table}[0] to {table}[{n - 1}]"
            raise ParameterError(
                f"{who} {key!r}: the case has {n} [[{table}]] table{'s' * (n > 1)} "
                f"({have}); use an index from 0 to {n - 1}")


def _apply(source: dict, overrides: Mapping[str, object], who: str = _VARY) -> dict:
    """A deep copy of the case-file dictionary ``source`` with ``overrides`` (key -> value)
    in place."""
    data = copy.deepcopy(source)
    check_keys(data, overrides, who)
    for key, value in overrides.items():
        table, index, name = _address(key, who)
        body = data.setdefault(table, {}) if index is None else data[table][index]
        if not isinstance(body, dict):
            raise ParameterError(f"{who} {key!r}: `{table}` of the case is not a table")
        body[name] = value
    return data


#: the kinds of key whose value may be one number (a list or a file name is not varied)
_NUMERIC = (NUMBER, INTEGER, INTEGER_OR_AUTO, NUMBER_OR_LIST, TABLE)


def _case_key(data: dict, base: Path | None, path: Path | None, solver: dict | None,
              key: str, who: str = "`key`") -> CaseKey:
    """The numeric case-file ``key`` of the case read from ``data`` (:meth:`Case.case_key`):
    its unit, whether whole, its value, and the case at another value (built as this one
    was, with the same ``[solver]`` overrides)."""
    table, index, name = _address(key, who)
    check_keys(data, [key], who)
    body = data.get(table) if index is None else data[table][index]
    value = body.get(name) if isinstance(body, dict) else None
    spec = SCHEMA[table][name]
    where = f"`{table}[{index}]`" if index is not None else f"[{table}]"
    if value is None:
        raise ParameterError(f"{who} {key!r}: the case's {where} does not set `{name}`; set it "
                             "in the case file to vary it, or choose a key the case sets")
    if spec.kind not in _NUMERIC or isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(f"{who} {key!r} = {_toml(value)} is not one number; choose a "
                             "numeric key (e.g. guides.T0, motion.v_max, loads[0].peak)")
    whole = spec.kind in (INTEGER, INTEGER_OR_AUTO)

    def make(v: float) -> Case:
        over = {key: int(v) if whole else float(v)}
        return case_from_dict(_apply(data, over, who), base=base, path=path, solver=solver)

    return CaseKey(key=key, unit=spec.unit or "1", integer=whole, value=float(value),
                   make=make)


def _check_sines(body) -> None:
    from ..analysis.budget import MAX_SINES

    for k in ("amplitudes", "frequencies", "phases"):
        if isinstance(body, dict):
            check_sines(k, len(body.get(k) or ()), MAX_SINES, CaseFileError)


def _plain(value):
    """``value`` with numpy scalars as Python numbers, arrays and tuples as lists (deeply)."""
    import numpy as np

    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist()) if value.ndim else _plain(value.item())
    if isinstance(value, np.generic):
        return value.item()
    return value


def _tuples(body: dict) -> dict:
    return {k: tuple(v) if isinstance(v, list) else v for k, v in body.items()}


def check_schema(data: dict) -> None:
    """Raise a CaseFileError for an unknown table or key, a missing one, or a wrong type."""
    for table in data:
        if table not in SCHEMA:
            raise CaseFileError(
                f"unknown table [{table}] in the case file; known tables are "
                + ", ".join(f"[{t}]" for t in SCHEMA)
            )
    for table in _REQUIRED_TABLES:
        if table not in data:
            raise CaseFileError(
                f"the case file has no [{table}] table; add it (see examples/paper.toml)"
            )
    for table, body in data.items():
        if table in _ARRAYS:
            _check_array(table, body)
            continue
        if not isinstance(body, dict):
            raise CaseFileError(f"`{table}` must be a [table], not {type(body).__name__}")
        _check_table(table, body, f"[{table}]")


def _check_array(table: str, body) -> None:
    """An array of tables ``[[table]]``: each item checked like a table, named ``table[k]``."""
    if not isinstance(body, list) or not all(isinstance(b, dict) for b in body):
        raise CaseFileError(f"`{table}` must be an array of tables, each headed [[{table}]]")
    if len(body) > _MAX_LOADS:
        raise CaseFileError(f"`{table}` has {len(body)} tables; hoistsim takes at most "
                            f"{_MAX_LOADS}: add loads of one kind into one table")
    for k, item in enumerate(body):
        _check_table(f"{table}[{k}]", item, f"[[{table}]] number {k}", SCHEMA[table])


def _check_table(table: str, body: dict, where: str, schema=None,
                 prefix: str | None = None) -> None:
    schema = SCHEMA[table] if schema is None else schema
    prefix = table if prefix is None else prefix
    for name, value in body.items():
        if name not in schema:
            raise CaseFileError(
                f"unknown key `{prefix}.{name}` = {_toml(value)}; known keys of {where} are "
                + ", ".join(schema)
            )
        check_type(f"{prefix}.{name}", value, schema[name])
    for name, spec in schema.items():
        if spec.required and name not in body:
            raise CaseFileError(f"`{prefix}.{name}` is missing; add it to {where}")


def check_type(name: str, value, spec: KeySpec) -> None:
    """Raise unless ``value`` has the type the case file promises for ``spec``, and lies in
    its physical range (the ``bounds`` declared beside the key)."""
    _check_kind(name, value, spec)
    refusal = out_of_range(name, value, spec)
    if refusal:
        raise CaseFileError(refusal)


def _check_kind(name: str, value, spec: KeySpec) -> None:
    u = f" [{spec.unit}]" if spec.unit else ""
    if spec.kind == STRING:
        if not isinstance(value, str):
            raise CaseFileError(f"`{name}` = {_toml(value)} must be a string (in quotes)")
    elif spec.kind == INTEGER:
        if isinstance(value, bool) or not isinstance(value, int):
            raise CaseFileError(f"`{name}` = {_toml(value)} must be a whole number")
        _not_huge(name, value, u)
    elif spec.kind == INTEGER_OR_AUTO:
        if value != "auto" and (isinstance(value, bool) or not isinstance(value, int)):
            raise CaseFileError(f"`{name}` = {_toml(value)} must be a whole number or \"auto\"")
        _not_huge(name, value, u)
    elif spec.kind == NUMBER:
        _check_number(name, value, u)
    elif spec.kind == NUMBER_OR_LIST:
        if isinstance(value, list):
            for k, item in enumerate(value):
                _check_number(f"{name}[{k}]", item, u)
        else:
            _check_number(name, value, u)
    elif spec.kind == CONVEYANCE:
        if value not in (1, "1", "partner", "both") or isinstance(value, bool | float):
            raise CaseFileError(f"`{name}` = {_toml(value)} must be 1 (the first conveyance), "
                                "\"partner\" or \"both\" (the default)")
    elif spec.kind == _GUIDES_TABLE:
        if not isinstance(value, dict):
            raise CaseFileError(f"`{name}` must be a table, [partner.guides], of the keys of "
                                "[guides]")
        _check_table("guides", value, "[partner.guides]", prefix=name)
    elif spec.kind == BOOLEAN:
        if not isinstance(value, bool):
            raise CaseFileError(f"`{name}` = {value!r} must be true or false")
    elif spec.kind == TABLE:
        if not isinstance(value, str):
            _check_number(name, value, u)
    elif spec.kind == NUMBERS:
        if not isinstance(value, list):
            raise CaseFileError(f"`{name}` = {_toml(value)} must be a list of numbers{u}, "
                                "e.g. [30.0]")
        for k, item in enumerate(value):
            _check_number(f"{name}[{k}]", item, u)


def _not_huge(name: str, value, u: str) -> None:
    """A whole number of hundreds of digits is refused before anything turns it into a
    float (an OverflowError deep inside numpy otherwise)."""
    from .._validate import LARGEST_WHOLE, shown

    if isinstance(value, int) and abs(value) > LARGEST_WHOLE:
        raise CaseFileError(f"`{name}` = {shown(value)}{u} is beyond any hoist or model (at "
                            f"most {LARGEST_WHOLE:.0e}); check the value and its units")


def _toml(value) -> str:
    """A value as the case file spells it (``true``, not Python's ``True``)."""
    return str(value).lower() if isinstance(value, bool) else repr(value)


def _check_number(name: str, value, u: str) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise CaseFileError(f"`{name}` = {_toml(value)} must be a number{u}")
    _not_huge(name, value, u)
    if not math.isfinite(value):
        raise CaseFileError(f"`{name}` = {value!r} must be a finite number{u}")


@functools.lru_cache(maxsize=1)
def file_keys() -> frozenset[tuple[str, str]]:
    """``(table, key)`` of every key whose text value is the path of a file the case reads:
    a number-or-table key, or a text key without fixed choices named ``file`` (or
    ``*_file``) or described as a CSV."""
    return frozenset(
        (table, name) for table, keys in SCHEMA.items() for name, spec in keys.items()
        if spec.kind == TABLE or (spec.kind == STRING and not spec.choices and (
            name == "file" or name.endswith("_file") or "csv" in (spec.help or "").lower())))


def schema_markdown() -> str:
    """The case-file reference (docs/case-file.md) from :data:`SCHEMA`."""
    rows = ["| table | key | type | meaning [unit] |", "|---|---|---|---|"]
    for table, keys in SCHEMA.items():
        for k, (name, spec) in enumerate(keys.items()):
            bracket = f"[[{table}]]" if table in _ARRAYS else f"[{table}]"
            head = f"`{bracket}`" if k == 0 else ""
            rows.append(f"| {head} | `{name}` | {spec.kind} | {spec.describe()} |")
    return "\n".join(rows) + "\n"


def solvers_markdown() -> str:
    """The table of solvers and the ``[solver]`` keys each reads (docs/architecture.md),
    from :data:`hoistsim.solvers.SOLVERS`."""
    from ..solvers import SOLVER_METHODS, SOLVERS, options_of

    rows = ["| `solver.method` | what it is | its own `[solver]` keys |", "|---|---|---|"]
    for name, what in SOLVER_METHODS.items():
        own = (", ".join(f"`{k}`" for k in keys_of(options_of(name))) if name in SOLVERS
               else "those of the solvers it runs")
        rows.append(f"| `{name}` | {what} | {own or 'none'} |")
    return "\n".join(rows) + "\n"


#: the markers between which docs/case-file.md carries :func:`schema_markdown`
KEYS_BEGIN = "<!-- case-file keys: generated by hoistsim.app.casefile.update_docs -->"
KEYS_END = "<!-- end of the case-file keys -->"
#: the markers between which docs/architecture.md carries :func:`solvers_markdown`
SOLVERS_BEGIN = "<!-- solvers: generated by hoistsim.app.casefile.update_docs -->"
SOLVERS_END = "<!-- end of the solvers -->"


def update_docs(root: str | Path) -> list[Path]:
    """Write the key table of :data:`SCHEMA` between the markers of docs/case-file.md
    (and the solvers' table of docs/architecture.md) under ``root``; ``python -m
    hoistsim.app.casefile`` does it for the checkout.  Returns the files changed."""
    changed = []
    for name, (begin, end, table) in (
            ("docs/case-file.md", (KEYS_BEGIN, KEYS_END, schema_markdown)),
            ("docs/architecture.md", (SOLVERS_BEGIN, SOLVERS_END, solvers_markdown))):
        p = Path(root) / name
        text = p.read_text(encoding="utf-8")
        a, b = text.index(begin) + len(begin), text.index(end)
        new = text[:a] + "\n" + table() + text[b:]
        if new != text:
            p.write_text(new, encoding="utf-8")
            changed.append(p)
    return changed


if __name__ == "__main__":  # pragma: no cover
    for changed in update_docs(Path(__file__).resolve().parents[3]):
        print(f"updated {changed}")
