"""A Sphinx extension: the reference pages, generated from the code at each build so that
they cannot drift (docs/reference/*.md are written before the sources are read).

* ``reference/cli.md``: every command and option, from the click group;
* ``reference/case-file.md``: every case-file key with its type, unit, default, range and
  meaning, from ``hoistsim.app.casefile.SCHEMA`` (where each key is declared);
* ``reference/variables.md``: every output variable with its unit and dimensions, from
  ``hoistsim.analysis.variables.VARIABLES``.
"""

from __future__ import annotations

from pathlib import Path

import click

__all__ = ["cli_markdown", "keys_markdown", "variables_markdown", "setup"]


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def cli_markdown() -> str:
    """Every command of ``hoistsim`` and its options, from click."""
    from hoistsim.app.cli import main

    lines = ["# Command line", "", "Generated from the command group at each build "
             "(`hoistsim COMMAND --help` prints the same).", ""]
    ctx = click.Context(main, info_name="hoistsim")
    lines += ["## hoistsim", "", main.help or "", ""]
    lines += _options(main, ctx)
    for name in sorted(main.list_commands(ctx)):
        cmd = main.get_command(ctx, name)
        sub = click.Context(cmd, info_name=name, parent=ctx)
        lines += [f"## hoistsim {name}", "", "```text", cmd.get_usage(sub).strip(), "```", ""]
        lines += [(cmd.help or "").strip(), ""]
        lines += _options(cmd, sub)
    return "\n".join(lines) + "\n"


def _options(cmd, ctx) -> list[str]:
    rows = ["| option | meaning |", "|---|---|"]
    n = 0
    for p in cmd.get_params(ctx):
        if not isinstance(p, click.Option) or p.hidden:
            continue
        record = p.get_help_record(ctx)
        if record is None:
            continue
        rows.append(f"| `{_cell(record[0])}` | {_cell(record[1])} |")
        n += 1
    return rows + [""] if n else []


def keys_markdown() -> str:
    """Every case-file key, from the schema the keys are declared in."""
    from hoistsim.app.casefile import _ARRAYS, SCHEMA

    lines = ["# Case-file keys", "",
             "Generated from the schema at each build: every key the case file accepts, with "
             "its type, unit, default, physical range and meaning (SI units).", ""]
    for table, keys in SCHEMA.items():
        head = f"[[{table}]]" if table in _ARRAYS else f"[{table}]"
        lines += [f"## `{head}`", "", "| key | type | unit | default | range | meaning |",
                  "|---|---|---|---|---|---|"]
        for name, spec in keys.items():
            default = ("required" if spec.required else "" if spec.default is None else
                       f"`{_toml(spec.default)}`")
            span = "" if spec.bounds is None else (
                f"±{spec.bounds[1]:g}" if spec.bounds[0] == -spec.bounds[1] else
                f"{spec.bounds[0]:g} to {spec.bounds[1]:g}")
            choices = (" (" + ", ".join(f'`"{c}"`' for c in spec.choices) + ")"
                       if spec.choices else "")
            lines.append(f"| `{name}` | {_cell(spec.kind)} | {_cell(spec.unit)} | {default} | "
                         f"{span} | {_cell(spec.help)}{choices} |")
        lines.append("")
    return "\n".join(lines) + "\n"


def _toml(value) -> str:
    from hoistsim._schema import toml_value

    return toml_value(value)


def variables_markdown() -> str:
    """Every output variable with its unit and dimensions, from the registry."""
    from hoistsim.analysis.variables import VARIABLES

    lines = ["# Output variables", "",
             "Generated from the variable registry at each build: the NetCDF variables of "
             "`hoistsim simulate`, `stability` and `sweep` (of a pair, each also on a leading "
             "`conveyance` dimension), and the per-case summaries of a sweep.", "",
             "| name | dimensions | unit | meaning |", "|---|---|---|---|"]
    for v in VARIABLES.values():
        dims = ", ".join(v.dims) if v.dims else "(one per case)"
        lines.append(f"| `{v.name}` | {dims} | {_cell(v.units)} | {_cell(v.long_name)} |")
    return "\n".join(lines) + "\n"


PAGES = {"cli.md": cli_markdown, "case-file.md": keys_markdown,
         "variables.md": variables_markdown}


def write_pages(folder: Path) -> list[Path]:
    """Write the generated pages into ``folder`` (only those whose text changed)."""
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for name, make in PAGES.items():
        p = folder / name
        text = make()
        if not p.exists() or p.read_text(encoding="utf-8") != text:
            p.write_text(text, encoding="utf-8")
        out.append(p)
    return out


def _generate(app) -> None:
    write_pages(Path(app.srcdir) / "reference")


def setup(app):
    app.connect("builder-inited", _generate)
    return {"version": "1", "parallel_read_safe": True}
