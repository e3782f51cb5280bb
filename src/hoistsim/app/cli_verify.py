"""``hoistsim verify``: the verification suite a user runs on their own install."""

from __future__ import annotations

import sys

import click

from .shell import _guarded, main, output_options

#: the columns of ``verify --out v.csv``, one row per check
CSV_HEADER = "case,exact,quantity,unit,expected,computed,error,tolerance,passed"


@main.command(name="verify")
@click.option("--quick", is_flag=True,
              help="A subset on coarser sizes, every family of rows represented (<= 10 s).")
@click.option("--out", type=str, default=None,
              help="Also write the table: " + CSV_HEADER + " (.csv), or the same variables "
                   "on a check dimension (.nc).")
@output_options
@_guarded
def verify_cmd(quick, out) -> None:
    """Check hoistsim against exact answers (docs/verification.md §8).

    Each row names its exact solution, the quantity, the expected and computed values, the
    error, the tolerance and the verdict: frozen frequencies against the Bessel equation,
    static sway against closed forms, the energy balance, the paper's printed values, a
    manufactured solution of the full model with its observed orders of convergence.

    Exit status: 0 when every check passes; 1 when one fails (the table is still printed
    and written); 2 on bad input (an existing --out without --overwrite, a wrong suffix).
    """
    from ..analysis.verify import verify
    from .cli_clearance import table_kind
    from .outputs import Outputs, write_netcdf, write_table

    kind = table_kind(out) if out is not None else None
    with Outputs("verify") as plan:
        if out is not None:
            plan.file("--out", out, kind, header=CSV_HEADER if kind == "csv" else None)
        plan.ready()
        table = verify(quick=quick, progress=_progress if sys.stderr.isatty() else None)
        if kind == "nc":
            write_netcdf(table, plan["--out"])
        elif kind == "csv":
            cols = CSV_HEADER.split(",")
            rows = zip(*(table[c].values.tolist() for c in cols), strict=True)
            write_table(plan["--out"], cols, list(rows))
    for line in lines(table):
        click.echo(line)
    click.echo(f"hoistsim verify: {table.attrs['wall_time']:.1f} s"
               + (" (--quick)" if quick else "") + (f"; wrote {out}" if out else ""), err=True)
    if not bool(table.attrs["all_passed"]):
        sys.exit(1)


def _progress(name: str) -> None:
    click.echo(f"hoistsim verify: {name} ...", err=True)


def lines(table) -> list[str]:
    """The table as text: a header, one line per check (case, quantity, expected, computed,
    unit, error, tolerance, PASS/FAIL) and ``N of M checks passed``."""
    case_w = max(len("case"), *(len(c) for c in table["case"].values.tolist()))
    out = [f"{'case':<{case_w}}  {'expected':>14} {'computed':>14} {'unit':<5} "
           f"{'error':>9} {'tolerance':>9}  verdict  quantity"]
    for k in range(table.sizes["check"]):
        r = {v: table[v].values[k].item() for v in table.data_vars}
        out.append(f"{r['case']:<{case_w}}  {r['expected']:>14.8g} {r['computed']:>14.8g} "
                   f"{r['unit']:<5} {r['error']:>9.2e} {r['tolerance']:>9.2e}  "
                   f"{'PASS' if r['passed'] else 'FAIL':<7}  {r['quantity']}")
    n, m = int(table["passed"].values.sum()), table.sizes["check"]
    out.append(f"{n} of {m} checks passed")
    return out
