"""Reading a spec: the file's bytes as UTF-8 text, the text as TOML, then validation.

The spec is data: values are read with :mod:`tomllib` and checked; nothing from the file is
ever evaluated. A file too large or nested too deep is refused before any validation.
"""
from __future__ import annotations

import hashlib
import tomllib
from dataclasses import replace
from pathlib import Path

from ..errors import SpecError
from .records import Spec
from .validation import validate_spec

#: Size limits (README, "Limits"): generous for whole-body models, small enough that a hostile
#: spec fails at once instead of deriving for hours.
MAX_FILE_BYTES = 10 * 1024 * 1024
MAX_NESTING = 32


def load_spec(path: str | Path) -> Spec:
    """Read and validate the spec file at ``path``."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            data = handle.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise SpecError(str(path), "", f"cannot read the file ({error.strerror})") from None
    if len(data) > MAX_FILE_BYTES:
        raise SpecError(str(path), "", f"the file is larger than {MAX_FILE_BYTES // 2**20} MB, the limit for a spec")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise SpecError(str(path), "", f"not UTF-8 text (byte 0x{data[error.start]:02x} at offset {error.start})"
                        ) from None
    return parse_spec(text, str(path))


def parse_spec(text: str, file: str = "<string>") -> Spec:
    """Validate spec ``text``; ``file`` is the name used in error messages."""
    if len(text) > MAX_FILE_BYTES:
        raise SpecError(file, "", f"the text is larger than {MAX_FILE_BYTES // 2**20} MB, the limit for a spec")
    try:
        data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, ValueError) as error:  # ValueError: an integer of > 4300 digits
        raise SpecError(file, "", f"not valid TOML: {error}") from None
    except RecursionError:
        raise SpecError(file, "", "not a spec: arrays or tables nested thousands of levels deep") from None
    _check_nesting(data, file)
    digest = hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()
    return replace(validate_spec(data, file), source_sha256=digest)


def _check_nesting(data: dict, file: str) -> None:
    """Refuse arrays or tables nested deeper than :data:`MAX_NESTING` (no spec needs more than 4)."""
    stack = [(data, 0)]
    while stack:
        value, depth = stack.pop()
        if depth > MAX_NESTING:
            raise SpecError(file, "", f"arrays or tables are nested more than {MAX_NESTING} levels deep")
        children = value.values() if isinstance(value, dict) else value if isinstance(value, list) else ()
        stack.extend((child, depth + 1) for child in children if isinstance(child, (dict, list)))
