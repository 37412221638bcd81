"""Fail when a docstring's cross-reference does not resolve in the API reference (`make docs`).

pdoc renders a Sphinx role (``:class:`Spec```, ``:func:`simulate```) as inline code and links it
when it can resolve the name; when it cannot, it leaves plain code and warns about nothing. This
check finds every role in the sources and reports each one whose target appears unlinked on any
page of the built reference (the same docstring is rendered on every page that re-exports its
object, where a bare name may not resolve: qualify it, ``nmsgen.errors.SpecError``). Targets in
other packages (``importlib.resources``) are not in the reference and are skipped.

Usage: python tests/support/check_doc_references.py SOURCE_DIR HTML_DIR
"""
from __future__ import annotations

import html
import importlib.util
import re
import sys
from pathlib import Path

ROLE = re.compile(r"(?::py)?:(mod|func|data|const|class|meth|attr|exc|obj):`([^`]+)`")
CODE = re.compile(r"<code>([^<]*)</code>")


def role_targets(source: Path) -> dict[str, list[str]]:
    """Each role's target as pdoc renders it (``name()`` for functions), with where it is written."""
    targets: dict[str, list[str]] = {}
    for path in sorted(source.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        for match in ROLE.finditer(text):
            target = match.group(2).lstrip("~")
            top = target.split(".")[0]
            if top != "nmsgen" and importlib.util.find_spec(top) is not None:
                continue
            if match.group(1) in ("func", "meth"):
                target += "()"
            line = text.count("\n", 0, match.start()) + 1
            targets.setdefault(target, []).append(f"{path}:{line}")
    return targets


def main(source: str, built: str) -> int:
    targets = role_targets(Path(source))
    pages = sorted(Path(built).rglob("*.html"))
    if not pages:
        print(f"no HTML pages in {built}", file=sys.stderr)
        return 1
    unresolved = set()
    for page in pages:
        for code in CODE.findall(page.read_text(encoding="utf-8")):
            code = html.unescape(code).lstrip("~")
            if code in targets:
                unresolved.add(code)
    for target in sorted(unresolved):
        print(f"unresolved reference {target!r} at {', '.join(targets[target])}", file=sys.stderr)
    return 1 if unresolved else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
