"""Frozen dataclasses of named values built from plain mappings (YAML files, command lines)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any


def typed_values(cls: type, values: Mapping[str, Any], what: str) -> dict[str, Any]:
    """``values`` with each cast to the type of its field's default in ``cls``.

    Raises ``ValueError`` naming unknown keys as "unknown <what> parameter(s): ..."."""
    defaults = {f.name: f.default for f in fields(cls)}
    unknown = sorted(set(values) - set(defaults))
    if unknown:
        raise ValueError(f"unknown {what} parameter(s): {', '.join(unknown)}")
    return {k: type(defaults[k])(v) for k, v in values.items()}


def record_from_mapping(cls: type, values: Mapping[str, Any], what: str) -> Any:
    """``cls(**values)`` with typed values, refusing unknown keys and what ``validate()`` refuses."""
    record = cls(**typed_values(cls, values, what))
    record.validate()
    return record
