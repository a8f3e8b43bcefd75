"""docs/parameters.md is what the declarations say today."""

from pathlib import Path

from tools.parameter_docs import render

DOC = Path(__file__).resolve().parents[2] / "docs" / "parameters.md"


def test_the_parameter_reference_is_generated_from_the_declarations():
    assert DOC.read_text(encoding="utf-8") == render(), (
        "docs/parameters.md is stale: run python -m tools.parameter_docs > docs/parameters.md"
    )


def test_every_parameter_is_in_the_reference():
    text = DOC.read_text(encoding="utf-8")
    for name in ("ADRC_PSI_B0", "FS_GCS_ENABLE", "MIS_END_ACTION"):
        assert f"| `{name}` |" in text
