"""The command registers every stage, and a stage that cannot be imported stops it loudly."""

from __future__ import annotations

import pytest

from dfpipe import cli


def test_every_stage_has_its_subcommand():
    sub = next(a for a in cli.build_parser()._actions if a.dest == "command")
    # each stage package registers its subcommand (kernels registers "compile"; intensity also "hazard",
    # the hazard matrix over the intensity maps of several scenarios)
    assert set(sub.choices) == {*cli.STAGES} - {"kernels"} | {"compile", "hazard"}


def test_a_stage_that_fails_to_import_is_an_error_not_a_missing_subcommand(monkeypatch):
    monkeypatch.setattr(cli, "STAGES", (*cli.STAGES, "no_such_stage"))
    with pytest.raises(ModuleNotFoundError, match="dfpipe.no_such_stage"):
        cli.build_parser()
