"""The compiled module; use the `dem2d` package (its stubs are in __init__.pyi)."""

from typing import Any

def __getattr__(name: str) -> Any: ...
