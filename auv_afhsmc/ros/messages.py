"""Message classes by type name, without rosidl_runtime_py (not on PyPI)."""
from __future__ import annotations

import importlib
from typing import Optional


def message_class(type_name: str) -> Optional[type]:
    """``pkg/msg/Type`` (or ``pkg/Type``) -> the installed message class, or None."""
    parts = type_name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or parts[1] != 'msg':
        return None
    try:
        return getattr(importlib.import_module(f'{parts[0]}.msg'), parts[2])
    except (ImportError, AttributeError):
        return None
