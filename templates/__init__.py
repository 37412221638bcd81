"""Code-generation templates: installed as the package ``nmsgen.templates`` (see pyproject.toml),
read by :mod:`nmsgen.codegen` with :mod:`importlib.resources`."""
