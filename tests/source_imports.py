"""What a package's own source imports, read from its syntax trees (nothing is imported)."""

from __future__ import annotations

import ast
from pathlib import Path


def imported_modules(folder: Path) -> set[str]:
    """The dotted names of the absolute imports in every .py file under ``folder``, at any depth
    (a function's lazy import too): ``import a.b`` gives ``a.b``, ``from a.b import c`` gives ``a.b``."""
    out: set[str] = set()
    for path in folder.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                out |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                out.add(node.module)
    return out
