"""Declaring node parameters with ranges, and refusing bad values with a clear message.

Imports rclpy lazily: only nodes use this module.
"""

from __future__ import annotations

from typing import Any


class ParameterValueError(ValueError):
    """A parameter value outside its range or set; the message names both."""


def declare(node: Any, name: str, default: Any, description: str, *, lo: float | None = None,
            hi: float | None = None, choices: tuple | None = None, step: float = 0.0) -> Any:  # fmt: skip
    """Declare ``name`` with a range (numbers) or a set of allowed values; return its value.

    rclpy refuses an out-of-range override at declaration; this turns that, and a value not in
    ``choices``, into :class:`ParameterValueError` naming the parameter and what is allowed.
    """
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
    from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

    desc = ParameterDescriptor(description=description)
    allowed = ""
    if lo is not None and hi is not None:
        if isinstance(default, bool):
            raise TypeError("ranges are for numbers")
        if isinstance(default, int):
            desc.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=int(step))]
        else:
            desc.floating_point_range = [FloatingPointRange(from_value=float(lo), to_value=float(hi), step=float(step))]
        allowed = f"in [{lo}, {hi}]"
    if choices is not None:
        desc.additional_constraints = "one of: " + ", ".join(map(str, choices))
        allowed = desc.additional_constraints
    try:
        value = node.declare_parameter(name, default, desc).value
    except InvalidParameterValueException as exc:
        raise ParameterValueError(
            f"parameter {name!r} of node {node.get_name()!r}: value must be {allowed} ({exc})"
        ) from None
    except InvalidParameterTypeException as exc:
        raise ParameterValueError(
            f"parameter {name!r} of node {node.get_name()!r}: wrong type, expected {type(default).__name__} ({exc})"
        ) from None
    if choices is not None:  # for an array, every element must be one of the choices
        bad = [v for v in (list(value) if isinstance(default, (list, tuple)) else [value]) if v not in choices]
        if bad:
            shown = bad[0] if not isinstance(default, (list, tuple)) else bad
            raise ParameterValueError(f"parameter {name!r} of node {node.get_name()!r}: {shown!r} is not {allowed}")
    return value
