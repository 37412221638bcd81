"""The Markdown report of a comparison with OpenSim, and its short summary for the terminal."""
from __future__ import annotations

from .opensim import Comparison, Quantity


def _number(value: float) -> str:
    return f"{value:.2e}"


def _verdict(passed: bool) -> str:
    return "pass" if passed else "FAIL"


def _worst_row(quantity: Quantity):
    return max(quantity.rows, key=lambda row: row.largest / row.tolerance, default=None)


def summary_lines(comparison: Comparison) -> list[str]:
    """One line per quantity (its worst row) and the verdict."""
    lines = []
    for quantity in comparison.quantities:
        row = _worst_row(quantity)
        detail = (f"{_number(row.largest)} {quantity.measure.split(' ')[0]} ({row.item}, {row.where}; "
                  f"tolerance {row.tolerance:g})" if row else f"nothing to compare ({quantity.note})")
        lines.append(f"{_verdict(quantity.passed):4}  {quantity.title}: {detail}")
    failed = sum(not q.passed for q in comparison.quantities)
    lines.append(f"{comparison.model}: {'all comparisons pass' if not failed else f'{failed} comparison(s) fail'} "
                 f"(OpenSim {comparison.opensim_version}, {comparison.states} states, seed {comparison.seed})")
    return lines


def _table(quantity: Quantity) -> list[str]:
    lines = [f"## {quantity.title} ({_verdict(quantity.passed)})", ""]
    if quantity.note:
        lines += [quantity.note[0].upper() + quantity.note[1:] + ".", ""]
    if not quantity.rows:
        return lines
    lines += [f"| | largest difference ({quantity.measure}) | where | tolerance | |", "|---|---|---|---|---|"]
    lines += [f"| {row.item} | {_number(row.largest)} | {row.where} | {row.tolerance:g} | {_verdict(row.passed)} |"
              for row in quantity.rows]
    return lines + [""]


def report_text(comparison: Comparison) -> str:
    """The report: the settings, a summary table, one table per quantity, and the notes."""
    lines = [f"# nmsgen compared with OpenSim: {comparison.model}", "",
             f"Spec: {comparison.spec}. OpenSim {comparison.opensim_version}. {comparison.states} random states "
             f"(seed {comparison.seed}) within the coordinates' ranges; a {comparison.duration:g}-s forward simulation. "
             f"Verdict: **{'all comparisons pass' if comparison.passed else 'a comparison fails'}**.", "",
             "| quantity | largest difference | where | tolerance | |", "|---|---|---|---|---|"]
    for quantity in comparison.quantities:
        row = _worst_row(quantity)
        if row is None:
            lines.append(f"| {quantity.title} | — | nothing to compare | | pass |")
        else:
            lines.append(f"| {quantity.title} | {_number(row.largest)} ({quantity.measure}) | {row.item}, {row.where} | "
                         f"{row.tolerance:g} | {_verdict(quantity.passed)} |")
    lines.append("")
    for quantity in comparison.quantities:
        lines += _table(quantity)
    if comparison.notes:
        lines += ["## Notes", ""] + [f"- {note}" for note in comparison.notes] + [""]
    lines += ["Tolerances (issue 10): accelerations 1e-9 relative to the norm of OpenSim's acceleration vector "
              "(at least 1); path lengths and moment arms 1e-9 m, 1e-6 m where OpenSim has a wrap object active; "
              "De Groote fiber and tendon forces 1e-6 relative (to the force, at least 1 N); the simulation's coordinates "
              "1e-5 rad (or m). A row shows the state or time where the difference is largest relative to its "
              "tolerance.", ""]
    return "\n".join(lines)


__all__ = ["report_text", "summary_lines"]
