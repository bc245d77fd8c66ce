"""A function that imports what it calls when first called: the study and
loading-test modules name the figures, tables and report blocks they use
without importing the plotting and analysis code with the registry (which
the workflow's process reads)."""

import importlib


def lazy(module, name):
    """`module.name`, imported at the first call; called with the caller's arguments."""
    def call(*args, **kwargs):
        return getattr(importlib.import_module(module), name)(*args, **kwargs)

    call.__name__ = call.__qualname__ = name
    call.__doc__ = f"{module}.{name}, imported when first called."
    return call
