"""Comparing nmsgen's build of an OpenSim model with OpenSim itself (``nmsgen compare-opensim``).

OpenSim runs in the user's own OpenSim 4.x Python, as a subprocess with JSON in and out
(:mod:`nmsgen.comparison.peer`; its script ``opensim_scripts/opensim_side.py`` is package data,
run by path, never imported); :mod:`nmsgen.comparison.opensim` samples the states, evaluates
nmsgen's side and compares quantity by quantity; :mod:`nmsgen.comparison.report` writes the
Markdown report. This package comes after the analyses: it builds and simulates.
"""
