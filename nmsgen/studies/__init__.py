"""The chapter's studies, each reproducible with ``nmsgen reproduce <name>``: a module with
``run`` (immutable results) and ``write`` (report, figures, tables), listed in :mod:`.registry`."""
