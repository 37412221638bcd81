"""Importing an OpenSim 4.x model (``.osim``) as an nmsgen spec (TOML text).

The importer is part of the spec stage: it reads the XML safely (:mod:`nmsgen.osim.xml_reading`),
maps bodies, joints and coordinates (:mod:`nmsgen.osim.skeleton`), muscles and their paths
(:mod:`nmsgen.osim.muscles`) and functions (:mod:`nmsgen.osim.functions`) onto the spec's
tables, and writes them as TOML (:mod:`nmsgen.osim.toml_text`). Names are kept as in the file
(changed only where they are not valid spec names, or taken, and then listed); every table's
``source`` names the element it came from. What the spec cannot carry is listed in the spec's
header and in one :class:`OsimImportWarning` — never dropped silently.
"""
from __future__ import annotations

import hashlib
import keyword
import re
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

from ..version import __version__
from . import toml_text
from .context import ImportContext
from .document import load_document
from .muscles import import_muscles
from .skeleton import import_skeleton
from .xml_reading import MAX_FILE_BYTES, OsimError, parse_xml

#: Model names a spec may not take (they would shadow a module); the importer appends ``_model``.
_TAKEN = frozenset(sys.stdlib_module_names) | {"casadi", "numpy", "sympy", "scipy", "matplotlib", "nmsgen",
                                                "mujoco", "pytest", "setuptools", "pip", "generated", "templates",
                                                "tests"}


class OsimImportWarning(UserWarning):
    """Parts of an ``.osim`` file that the spec does not carry (each listed)."""


@dataclass(frozen=True)
class Imported:
    """An imported model: the spec's TOML ``text`` and what was not imported, renamed or noted."""

    text: str
    not_imported: tuple[str, ...]
    renamed: tuple[str, ...]
    notes: tuple[str, ...]


def import_osim(path: str | Path, skeleton: bool = False, *, warn: bool = True) -> Imported:
    """Import the ``.osim`` file at ``path`` (``skeleton=True``: without muscles and other forces).

    Raises :class:`OsimError` (file, element, problem) for anything that cannot be imported
    faithfully; warns once (:class:`OsimImportWarning`) listing what is left out."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            data = handle.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise OsimError(str(path), "", f"cannot read the file ({error.strerror})") from None
    result = import_osim_bytes(data, str(path), skeleton)
    if warn and result.not_imported:
        warnings.warn(OsimImportWarning(f"{path}: not imported ({len(result.not_imported)}): "
                                        + "; ".join(result.not_imported)), stacklevel=2)
    return result


def import_osim_bytes(data: bytes, file: str, skeleton: bool = False) -> Imported:
    """:func:`import_osim` of the file's bytes (``file`` names it in errors and the header)."""
    document = load_document(parse_xml(data, file), file)
    context = ImportContext(document)
    bones = import_skeleton(context)
    muscles = []
    if skeleton:
        forces = [c.label for c in document.set_members("ForceSet")]
        if forces:
            context.skip(f"left out by --skeleton: {len(forces)} forces ({', '.join(forces)})")
    else:
        muscles = import_muscles(context, bones)
    for set_tag in ("MarkerSet", "ContactGeometrySet", "ProbeSet", "ControllerSet", "ComponentSet"):
        members = document.set_members(set_tag)
        if members:
            context.skip(f"{set_tag}: {len(members)} ({', '.join(c.label for c in members)})")
    model_name = _model_name(context, document.model.get("name", "") or Path(file).stem)
    model = {"name": model_name, "description": f"Imported from {Path(file).name} (OpenSim)",
             "gravity": bones.gravity, "source": f"osim: {Path(file).name} <Model name=\"{document.model.get('name', '')}\">"}
    lines = _header(file, data, document.version, context)
    lines += [""] + toml_text.table("model", model)
    for key, tables in (("segments", bones.segments), ("joints", bones.joints), ("couplers", bones.couplers),
                        ("muscles", muscles)):
        for entry in tables:
            lines += [""] + toml_text.table(key, entry, array=True)
    return Imported(text="\n".join(lines) + "\n", not_imported=tuple(context.not_imported),
                    renamed=tuple(context.renamed), notes=tuple(context.notes))


def _model_name(context: ImportContext, original: str) -> str:
    stem = re.sub(r"\.osim$", "", original)
    name = context.name(stem, "<Model>") if stem else context.name("imported", "<Model>")
    if keyword.iskeyword(name) or keyword.issoftkeyword(name) or name in _TAKEN:
        name = context.name(f"{name}_model", "<Model>")
    return name


def _header(file: str, data: bytes, version: int, context: ImportContext) -> list[str]:
    comment = toml_text.comment
    lines = [comment(f"Imported from {Path(file).name} by `nmsgen import-osim` (nmsgen {__version__}); "
                     f"OpenSim document version {version}."),
             comment(f"SHA-256 of the file: {hashlib.sha256(data).hexdigest()}"),
             comment("Muscles: De Groote et al. (2016) (model = \"de_groote_2016\"); substituted_from names the "
                     "file's muscle model.")]
    for title, items in (("Not imported", context.not_imported), ("Renamed", context.renamed),
                         ("Notes", context.notes)):
        lines.append("#")
        lines.append(comment(f"{title} ({len(items)}):" if items else f"{title}: nothing."))
        lines += [comment(f"  - {item}") for item in items]
    return lines


__all__ = ["Imported", "OsimError", "OsimImportWarning", "import_osim", "import_osim_bytes"]
