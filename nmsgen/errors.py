"""Errors nmsgen raises for bad input: each names the file, the field and the problem."""
from __future__ import annotations


def printable(text: str) -> str:
    """``text`` with every control character (newline, tab, escape, ...) written as its escape
    sequence, so that a message from user input is one line and cannot fake another."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class NmsgenError(Exception):
    """Base class of every error nmsgen raises on purpose. Its text is always one printable line."""

    def __str__(self) -> str:
        return printable(super().__str__())


class SpecError(NmsgenError):
    """A spec file is unreadable or invalid.

    ``str(error)`` reads ``"<file>: <field>: <problem>"`` so a user can go straight to the line.
    """

    def __init__(self, file: str, field: str, problem: str) -> None:
        self.file = file
        self.field = field
        self.problem = problem
        super().__init__(f"{file}: {field}: {problem}" if field else f"{file}: {problem}")


class ModelError(NmsgenError):
    """A request to a model names something it does not have, or has the wrong shape."""


class ToolchainError(NmsgenError):
    """An external tool (the C compiler) is missing or failed."""


class CacheError(ToolchainError):
    """The C library cache cannot be used: unwritable, or not private to this user (a file or
    directory owned by someone else, writable by group or others, or a symbolic link)."""


class SimulationError(NmsgenError):
    """An integration failed or produced non-finite states: says when, which state, and why
    that is likely (a fascicle length ≤ 0, a muscle force > 100 F0, a tiny junction mass, tolerances)."""


class OutputError(NmsgenError):
    """An output path cannot or may not be written (a directory, no permission, a user's file)."""


class ValueRuleError(ModelError):
    """A parameter, input or state value breaks its rule (:data:`nmsgen.parameters.RULES`):
    ``name`` is what was set, ``value`` the value, ``problem`` the rule's message."""

    def __init__(self, kind: str, name: str, value: float, problem: str) -> None:
        self.kind = kind
        self.name = name
        self.value = value
        self.problem = problem
        super().__init__(f"{kind} {name} = {value:g}: {problem}")
