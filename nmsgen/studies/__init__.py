"""The chapter's studies, each reproducible with ``nmsgen reproduce <name>``."""
