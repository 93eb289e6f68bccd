"""Options as dataclass fields: each entry point (and each config) is one dataclass whose
fields are its command-line options.

A field's ``metadata["help"]`` is its ``--help`` text; ``metadata["choices"]`` limits it.
"""
from __future__ import annotations

import argparse
import dataclasses
import typing


def arg(default, help: str, choices=None, positional: bool = False, **kw):
    """A dataclass field that is also a command-line option (or a positional argument)."""
    meta = {"help": help, "positional": positional}
    if choices is not None:
        meta["choices"] = tuple(choices)
    if isinstance(default, (list, dict, set)):
        return dataclasses.field(default_factory=lambda: default, metadata=meta, **kw)
    return dataclasses.field(default=default, metadata=meta, **kw)


def _parse_optional_float(text: str):
    return None if text.lower() in ("none", "off", "") else float(text)


def add_arguments(parser: argparse.ArgumentParser, cls) -> None:
    """Add one ``--option`` per field of the dataclass ``cls``."""
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        if "help" not in f.metadata:
            continue
        name = "--" + f.name.replace("_", "-")
        kind = hints[f.name]
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        kw = dict(help=f"{f.metadata['help']} (default: {default})", default=default)
        if "choices" in f.metadata:
            kw["choices"] = f.metadata["choices"]
        if f.metadata.get("positional"):
            parser.add_argument(f.name, nargs="?", **kw)
            continue
        if kind is bool:
            parser.add_argument(name, action=argparse.BooleanOptionalAction, **kw)
            continue
        if typing.get_origin(kind) in (list, tuple):
            inner = typing.get_args(kind)[0]
            parser.add_argument(name, type=inner, nargs="+", **kw)
            continue
        args = [a for a in typing.get_args(kind) if a is not type(None)]
        if args and type(None) in typing.get_args(kind):
            kw["type"] = _parse_optional_float if args[0] is float else args[0]
        else:
            kw["type"] = kind
        parser.add_argument(name, **kw)


def from_namespace(cls, ns: argparse.Namespace):
    """Build ``cls`` from parsed arguments (fields without options keep their defaults)."""
    names = {f.name for f in dataclasses.fields(cls) if "help" in f.metadata}
    return cls(**{k: v for k, v in vars(ns).items() if k in names})


def documented(cls):
    """Append each field's ``--help`` text to the docstring of the dataclass ``cls``, so that
    ``help(cls)`` documents every field with the very line ``--help`` prints (one text, where
    the field is defined)."""
    lines = []
    for f in dataclasses.fields(cls):
        if "help" not in f.metadata:
            continue
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        choices = f"; one of {', '.join(map(str, f.metadata['choices']))}" if "choices" in f.metadata else ""
        lines.append(f"    {f.name} (default {default!r}{choices}): {f.metadata['help']}")
    cls.__doc__ = (cls.__doc__ or "").rstrip() + "\n\n    Fields (the text of each is its ``--help`` line):\n\n" + "\n".join(lines) + "\n"
    return cls

