"""``smcflow records``: what smcflow reads from each record file, before any fitting.

The same reading as ``calibrate`` (:func:`smcflow.calibration.read_records`), so that a user can
check columns, units, encoding and SI ranges first. ``--json FILE`` (``-`` for standard output)
writes::

    {"records": [{"file", "name", "format", "encoding",
                  "columns": {"time": {"name", "unit"},
                              "displacement": {"name", "unit", "kind"},
                              "force": {"name", "unit"}},
                  "n", "time_s": [min, max], "displacement_m": [min, max], "force_N": [min, max],
                  "alternatives": [{"quantity", "name"}], "notes": [...]}],
     "failed": [{"file", "reason"}]}

The exit status is non-zero only when every file failed.
"""
from __future__ import annotations

import sys

import click

from smcflow.cli._options import input_files, json_option, quiet_option, write_json
from smcflow.errors import InputError

__all__ = ["command", "records_document", "format_records"]


def _range(a):
    return [float(a.min()) + 0.0, float(a.max()) + 0.0]      # + 0.0: no -0.0 in the document


def records_document(paths, columns=None) -> dict:
    """The ``records``/``failed`` document of the module docstring for ``paths``."""
    from smcflow.calibration.records import read_records

    out, failed = [], []
    for path in paths:
        try:
            recs = read_records(path, columns=columns)
        except InputError as e:
            failed.append({"file": str(path), "reason": str(e)})
            continue
        for r in recs:
            (tn, dn, fn), (tu, du, fu) = r.columns, r.units
            out.append({"file": str(path), "name": r.name, "format": r.layout, "encoding": r.encoding,
                        "columns": {"time": {"name": tn, "unit": tu},
                                    "displacement": {"name": dn, "unit": du, "kind": r.kind},
                                    "force": {"name": fn, "unit": fu}},
                        "n": int(r.time.size), "time_s": _range(r.time),
                        "displacement_m": _range(r.displacement), "force_N": _range(r.force),
                        "alternatives": [{"quantity": q, "name": n} for q, n in r.alternatives],
                        "notes": list(r.notes)})
    return {"records": out, "failed": failed}


def format_records(doc: dict) -> str:
    """Readable table of a records document (lab units: s, mm, kN)."""
    head = (f"{'name':<24} {'format':<19} {'encoding':<10} {'n':>6}  {'time (s)':>17}  "
            f"{'displacement (mm)':>19} {'kind':<9}  {'force (kN)':>19}  columns")
    lines = [head]
    for r in doc["records"]:
        c = r["columns"]
        t, d, f = r["time_s"], r["displacement_m"], r["force_N"]
        lines.append(f"{r['name'][:24]:<24} {r['format']:<19} {r['encoding'][:10]:<10} {r['n']:>6}  "
                     f"{t[0]:>8.4g}..{t[1]:<8.4g} {d[0] * 1e3:>9.4g}..{d[1] * 1e3:<9.4g} "
                     f"{c['displacement']['kind']:<9} {f[0] * 1e-3:>9.4g}..{f[1] * 1e-3:<9.4g} "
                     f"{c['time']['name']} [{c['time']['unit']}], {c['displacement']['name']} "
                     f"[{c['displacement']['unit']}], {c['force']['name']} [{c['force']['unit']}]  "
                     f"({r['file']})")
        for a in r["alternatives"]:
            lines.append(f"{'':<24}   not chosen: {a['quantity']} {a['name']!r}")
        for n in r["notes"]:
            lines.append(f"{'':<24}   note: {n}")
    for f in doc["failed"]:
        lines.append(f"FAILED {f['file']}: {f['reason']}")
    return "\n".join(lines)


@click.command(name="records")
@click.argument("files", nargs=-1, required=True, type=str, callback=input_files)
@click.option("--columns", help="Column mapping: time=COL[:UNIT],displacement=COL[:UNIT],force=COL[:UNIT]; "
                                "an empty COL keeps the column found by name (time=:s).")
@json_option()
@quiet_option("No table (errors are still printed).")
def command(files, columns, json_out, quiet):
    """Show what smcflow reads from each record FILE (columns, units, SI ranges), before fitting."""
    doc = records_document(files, columns)
    if json_out is not None:
        write_json(doc, json_out)
    if json_out != "-" and not quiet:
        click.echo(format_records(doc))
    if doc["failed"] and not doc["records"]:
        click.echo(f"error: none of the {len(doc['failed'])} file(s) could be read", err=True)
        return 1
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(command())
