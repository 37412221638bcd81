"""The muscular system: Brown–Scott–Loeb muscle components and their musculotendon assembly.

* :mod:`.parameter_sets` — the published parameter tables, selectable by name;
* :mod:`.components` — each component as a pure function returning SymPy expressions;
* :mod:`.activation` — constant, direct, first-order and Virtual Muscle activation;
* :mod:`.assembly` — a musculotendon unit (fiber populations, tendon, junction mass) as forces
  and state equations, for the symbolic model.

Naming: the chapter (Brown & Loeb 2000) calls the thick-filament compression element PE1 and the
passive stretch element PE2; Virtual Muscle (Cheng, Brown & Loeb 2000; Song et al. 2008) uses
the opposite (PE1 = stretch, PE2 = compression). nmsgen uses descriptive names only:
``passive_stretch`` (chapter PE2, VM PE1) and ``thick_filament_compression`` (chapter PE1, VM
PE2). See :mod:`nmsgen.conventions`.
"""
