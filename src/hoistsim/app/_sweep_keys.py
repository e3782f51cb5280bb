"""The keys of a sweep (:mod:`.sweep`): ``--vary`` specifications, the cases they make, and
the name of each finished case.

A key is ``table.name`` or, in an array of tables, ``table[index].name``.  A finished case
is named by a hash of its case-file dictionary, the settings and the bytes of every file
the case references, so that a changed table is a new case.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .._schema import BOOLEAN, INTEGER_OR_AUTO, NUMBERS
from ..errors import ParameterError
from .casefile import (  # noqa: F401 - _address, check_keys, _apply: the sweep's API
    _ARRAYS,
    _KEY,
    SCHEMA,
    _address,
    _apply,
    check_keys,
    file_keys,
)

#: values one ``--vary`` may list (the product is checked by app.prepare.check_sweep)
MAX_VALUES = 1_000_000



# ----------------------------------------------------------------------------
def parse_vary(spec: str) -> tuple[str, list]:
    """``table.key=START:STOP:NUM`` (evenly spaced, both ends) or ``table.key=a,b,c``."""
    if "=" not in spec:
        raise ParameterError(
            f"`--vary` = {spec!r} must be KEY=START:STOP:NUM or KEY=a,b,c, "
            "e.g. system.T0=1e4:1e5:10"
        )
    key, text = (s.strip() for s in spec.split("=", 1))
    table, index, name = _address(key)
    if table in _ARRAYS and index is None:
        raise ParameterError(
            f"`--vary` key {key!r} (= {text!r}) is a key of [[{table}]], an array of tables: "
            f"name one table by its index, e.g. --vary {table}[0].{name}={text} for the "
            f"first [[{table}]] of the case file")
    if table not in _ARRAYS and index is not None:
        raise ParameterError(f"`--vary` key {key!r}: [{table}] is one table, not an array "
                             f"of tables; write {table}.{name}")
    kind = SCHEMA[table][name].kind
    if kind == NUMBERS:
        raise ParameterError(
            f"`--vary` key {key!r} (= {text!r}) takes a list of numbers; a sweep gives each "
            "case one value of a key: vary a key that takes one value, or write one case "
            "file per list")
    if ":" in text:
        parts = text.split(":")
        try:
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
        except (ValueError, IndexError):
            raise ParameterError(
                f"`--vary {key}` = {text!r} must be START:STOP:NUM with a whole NUM >= 1"
            ) from None
        if len(parts) != 3 or num < 1 or not (math.isfinite(start) and math.isfinite(stop)):
            raise ParameterError(f"`--vary {key}` = {text!r} must be START:STOP:NUM, NUM >= 1")
        if num > MAX_VALUES:
            raise ParameterError(f"`--vary {key}` asks for {num} values; a sweep takes at most "
                                 f"{MAX_VALUES} values of one key: use a smaller NUM")
        values = list(np.linspace(start, stop, num))
    else:
        values = [_literal(v.strip()) for v in text.split(",") if v.strip()]
        if not values:
            raise ParameterError(f"`--vary {key}` has no values")
    values = _typed(key, kind, values)
    return key, values


def _typed(key: str, kind: str, values: list) -> list:
    def num(v):
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise ParameterError(f"`--vary {key}` takes numbers, got {v!r}") from None
        if not math.isfinite(x):
            raise ParameterError(f"`--vary {key}` takes finite numbers, got {v!r}")
        return x

    if kind == BOOLEAN:
        flags = {"true": True, "false": False, True: True, False: False}
        if any(v not in flags for v in values if isinstance(v, str | bool)) or any(
                not isinstance(v, str | bool) for v in values):
            raise ParameterError(f"`--vary {key}` takes true or false, got {values}")
        return [flags[v] for v in values]
    if kind == INTEGER_OR_AUTO and all(v == "auto" for v in values):
        return values
    if kind in ("integer", INTEGER_OR_AUTO):
        if any(v == "auto" for v in values):
            raise ParameterError(f"`--vary {key}` takes whole numbers or \"auto\" alone, "
                                 f"got {values}")
        values = [num(v) for v in values]
        if any(float(v) != int(float(v)) for v in values):
            raise ParameterError(f"`--vary {key}` takes whole numbers, got {values}")
        values = [int(float(v)) for v in values]
    elif kind == "number":
        if any(isinstance(v, str) for v in values):
            raise ParameterError(f"`--vary {key}` takes numbers, got {values}")
        values = [float(v) for v in values]
    return values


def _unit(key: str) -> str:
    """The SI unit of a case-file key ``table.name`` ("1" when dimensionless or text)."""
    m = _KEY.fullmatch(key)
    spec = SCHEMA.get(m["table"], {}).get(m["name"]) if m else None
    return (spec.unit if spec is not None else "") or "1"


def _literal(text: str):
    try:
        return float(text)
    except ValueError:
        return text


def _combinations(grid: Mapping[str, Sequence]):
    keys = list(grid)
    for idx in itertools.product(*(range(len(grid[k])) for k in keys)):
        yield idx, {k: grid[k][i] for k, i in zip(keys, idx, strict=True)}


def _key(data: dict, settings: dict, base: str | Path | None = None,
         cache: dict | None = None) -> str:
    """The name of a finished case: a hash of the case, the settings and the bytes of every
    file the case references (a changed table is a new case)."""
    whole = {"case": data, "settings": settings}
    files = _input_files(data, base, {} if cache is None else cache)
    if files:  # a case without files keeps the key it always had
        whole["files"] = files
    blob = json.dumps(whole, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def _input_files(data: dict, base, cache: dict) -> dict[str, str]:
    """``{key: sha256 of the file's bytes}`` for every file-valued key of the case (a text
    that says why for a file that cannot be read: then the case fails, and is retried with a
    new key once the file is there)."""
    out = {}
    for table, body in data.items():
        items = body if isinstance(body, list) else [body]
        for k, item in enumerate(items):
            if not isinstance(item, dict):
                continue
            for name, value in item.items():
                if (table, name) in file_keys() and isinstance(value, str):
                    where = f"{table}[{k}].{name}" if isinstance(body, list) else \
                        f"{table}.{name}"
                    out[where] = _digest(((Path(base) if base else Path(".")) / value), cache)
    return out


def _digest(path: Path, cache: dict) -> str:
    import os
    import stat

    try:
        path = path.resolve()
    except (OSError, RuntimeError):
        pass
    if path in cache:
        return cache[path]
    try:
        st = path.stat()
        if not stat.S_ISREG(st.st_mode):
            digest = "not a regular file"
        else:
            h = hashlib.sha256()
            with open(path, "rb") as fh:
                while chunk := fh.read(1 << 20):
                    h.update(chunk)
            digest = h.hexdigest()
    except OSError as err:
        digest = f"unreadable: {os.strerror(err.errno) if err.errno else err}"
    cache[path] = digest
    return digest
