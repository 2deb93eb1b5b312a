"""The Debian packages shadelab needs, from the one list (debian-packages.txt, which
scripts/setup installs): which package holds a library or tool shadelab loads, for the fix a
failure names (a context that cannot start, `shadelab doctor`'s missing packages and tools).
"""

from __future__ import annotations

from pathlib import Path

PACKAGES_FILE = Path(__file__).resolve().parent.parent / "debian-packages.txt"


def packages() -> list[tuple[str, str, str]]:
    """(package, the file of it shadelab loads or '-', what for), from debian-packages.txt."""
    rows = []
    for line in PACKAGES_FILE.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, provides, what = (line.split(None, 2) + ["", ""])[:3]
            rows.append((name, provides, what))
    return rows


def package_of(filename: str) -> str | None:
    return next((p for p, f, _ in packages() if f == filename), None)
