"""``python -m nmsgen.cli``: the ``nmsgen`` command."""
import sys

from . import main

sys.exit(main())
