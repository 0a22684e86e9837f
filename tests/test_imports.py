"""Every module imports on its own, whichever is imported first (no import cycles bite)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"

# Each module imported first, in a fresh robtest: a module that only imports
# when another was loaded before it fails here.
SCRIPT = r"""
import importlib, sys
failed = []
for name in sys.argv[1:]:
    for loaded in [m for m in sys.modules if m == "robtest" or m.startswith("robtest.")]:
        del sys.modules[loaded]
    try:
        importlib.import_module(name)
    except Exception as exc:
        failed.append(f"{name}: {type(exc).__name__}: {exc}")
print("\n".join(failed))
sys.exit(1 if failed else 0)
"""


def test_every_module_imports_first():
    modules = sorted(
        ".".join(p.relative_to(SRC).with_suffix("").parts).removesuffix(".__init__")
        for p in (SRC / "robtest").rglob("*.py")
        if p.name != "__main__.py"
    )
    assert len(modules) > 50
    proc = subprocess.run([sys.executable, "-c", SCRIPT, *modules], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
