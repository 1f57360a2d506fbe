"""Replacing a generated section of the package README, between two HTML comment markers; used
by the scripts that write its results tables (``torchrl_report.py``, ``benchmarl_report.py``)."""

import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def replace_section(name: str, body: str, check: bool) -> None:
    """Puts ``body`` between ``<!-- {name}:begin -->`` and ``<!-- {name}:end -->``; with ``check``,
    only exits 1 (naming the section) if the README differs from that."""
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    text = README.read_text()
    if begin not in text or end not in text:
        sys.exit(f"{README}: the markers {begin} and {end} are missing")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    new = f"{head}{begin}\n{body}\n{end}{tail}"
    if check:
        sys.exit(0 if new == text else f"the README's {name} section is not that of the committed results (run without --check)")
    README.write_text(new)
