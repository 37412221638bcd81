"""``python -m nmsgen``: the ``nmsgen`` command."""
import sys

from .cli import main

sys.exit(main())
