"""A package's exported names imported from their modules on first access (PEP 562).

``limbtrack.sensors`` and ``limbtrack.preprocessing`` export names defined in their modules; with
``export_loader`` as the package's module ``__getattr__`` importing one module of the package
(``limbtrack.sensors.orientation``, say) does not import the others (simulators, loaders,
scipy.signal), which keeps the live command's start-up short.
"""

from __future__ import annotations

import importlib
import sys
from typing import Callable, Iterable, Mapping


def export_owners(exports: Mapping[str, Iterable[str]]) -> dict[str, str]:
    """Exported name -> the module defining it, from ``exports`` (module -> its exported names)."""
    return {name: module for module, names in exports.items() for name in names}


def export_loader(package: str, owners: Mapping[str, str]) -> Callable[[str], object]:
    """The module ``__getattr__`` of ``package``: an exported name is imported from its module
    (``owners``: name -> module of ``package``) on first access and kept as the package's
    attribute; another name raises ``AttributeError``."""

    def load(name: str) -> object:
        module = owners.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f".{module}", package), name)
        setattr(sys.modules[package], name, value)
        return value

    return load


def export_dir(package: str, names: Iterable[str]) -> Callable[[], list[str]]:
    """The module ``__dir__`` of ``package``: its attributes so far and its exported ``names``."""

    def listing() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(names))

    return listing


__all__ = ["export_dir", "export_loader", "export_owners"]
