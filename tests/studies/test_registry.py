"""The study registry drives ``nmsgen reproduce``: its choices, its help and the options each
study accepts; every study is a run() returning an immutable record and a write()."""
from __future__ import annotations

import argparse
import dataclasses
import typing
from pathlib import Path

import pytest

from nmsgen import cli
from nmsgen.cli import main
from nmsgen.studies import preflex, preflex_output
from nmsgen.studies.options import OPTIONS, Knockout
from nmsgen.studies.registry import STUDIES, Study, StudyOptionError, check_options

from conftest import preflex_variants


def _reproduce_parser() -> argparse.ArgumentParser:
    commands = next(a for a in cli.parser()._actions if isinstance(a, argparse._SubParsersAction))
    return commands.choices["reproduce"]


def test_the_cli_choices_and_help_are_the_registry():
    study = next(a for a in _reproduce_parser()._actions if a.dest == "study")
    assert list(study.choices) == list(STUDIES)
    for entry in STUDIES.values():
        assert f"{entry.name}: {entry.description}" in study.help


@pytest.mark.parametrize("name", list(STUDIES))
def test_every_registered_option_is_accepted(name):
    check_options(name, {option: object() for option in STUDIES[name].options})
    assert set(STUDIES[name].options) <= set(OPTIONS)


@pytest.mark.parametrize("name, option", [(n, o) for n in STUDIES for o in list(OPTIONS) + ["speed"]
                                          if o not in STUDIES[n].options])
def test_an_option_a_study_does_not_take_is_refused_naming_both(name, option):
    with pytest.raises(StudyOptionError) as caught:
        check_options(name, {option: object()})
    assert (caught.value.study, caught.value.option) == (name, option)
    message = str(caught.value)
    assert f"the study '{name}' does not take" in message and OPTIONS.get(option, option) in message
    assert "\n" not in message


@pytest.mark.parametrize("name", list(STUDIES))
def test_every_study_runs_into_an_immutable_record_and_writes_it(name):
    entry = STUDIES[name]
    result = typing.get_type_hints(entry.run)["return"]
    assert dataclasses.is_dataclass(result) and result.__dataclass_params__.frozen
    assert list(typing.get_type_hints(entry.write)) == ["results", "directory", "return"]


def test_the_preflex_writer_only_writes(tmp_path, monkeypatch):
    def no_run(*args, **kwargs):
        raise AssertionError("the writer ran the study")

    results = preflex.PreflexResults(variants=preflex_variants(), timings={"total": 1.0})
    for name in ("run", "load_models", "solve_patterns", "simulate_variant", "impedance_variant"):
        monkeypatch.setattr(preflex, name, no_run)
    report = preflex_output.write(results, tmp_path)
    assert report == tmp_path / "preflex.md" and "## Claims of section 3.4" in report.read_text()


def _recording_study(received: dict) -> Study:
    def run(knockout: Knockout | None = None):
        received["knockout"] = knockout
        return "results"

    def write(results, directory: Path) -> Path:
        received["results"] = results
        (directory / "report.md").write_text("report\n")
        return directory / "report.md"

    return Study(name="preflex", description="records what it is given", run=run, write=write, options=("knockout",))


def test_reproduce_passes_a_knockout_to_a_study_that_takes_it(tmp_path, monkeypatch, capsys):
    received: dict = {}
    monkeypatch.setattr("nmsgen.cli.studies._study", lambda name: _recording_study(received))
    assert main(["reproduce", "preflex", "--knockout", "force_velocity=false", "--remove-muscle", "elbow_flexor",
                 "-o", str(tmp_path / "out")]) == 0
    assert received["results"] == "results"
    assert isinstance(received["knockout"], Knockout)
    assert received["knockout"].description == "force_velocity=False without elbow_flexor"
    assert (tmp_path / "out" / "report.md").read_text() == "report\n"


def test_reproduce_without_options_passes_none(tmp_path, monkeypatch, capsys):
    received: dict = {}
    monkeypatch.setattr("nmsgen.cli.studies._study", lambda name: _recording_study(received))
    assert main(["reproduce", "preflex", "-o", str(tmp_path / "out")]) == 0
    assert received["knockout"] is None


@pytest.mark.parametrize("name", [n for n in STUDIES if "knockout" not in STUDIES[n].options])
def test_reproduce_refuses_a_knockout_through_the_registry(name, tmp_path, capsys):
    assert main(["reproduce", name, "--knockout", "passive=false", "-o", str(tmp_path / "out")]) == 2
    error = capsys.readouterr().err.strip()
    assert error == f"nmsgen: error: --knockout: the study '{name}' does not take knockouts (only preflex does)"
    assert not (tmp_path / "out").exists()
