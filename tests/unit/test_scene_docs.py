"""docs/scenes.md documents every key of the schemas (regenerate: python -m dfpipe.schema_doc)."""

from pathlib import Path

from dfpipe.schema_doc import render

DOC = Path(__file__).resolve().parents[2] / "docs" / "scenes.md"


def test_scene_docs_list_every_schema_key():
    text = DOC.read_text(encoding="utf-8")
    assert render(text) == text, "docs/scenes.md is stale: run `python -m dfpipe.schema_doc`"
