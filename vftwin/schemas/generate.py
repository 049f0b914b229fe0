"""JSON Schema files of the file formats, generated from the models (docs/schemas/)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from vftwin.schemas import FILE_SCHEMAS

SCHEMAS_DIR = Path(__file__).resolve().parents[2] / "docs" / "schemas"
BASE_URL = "https://vftwin.invalid/schemas/"  # an identifier, not a download location


def schema_documents() -> dict[str, str]:
    """File name -> the JSON Schema text, exactly as shipped."""
    out: dict[str, str] = {}
    for fname, model in FILE_SCHEMAS.items():
        doc: dict[str, Any] = {
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": BASE_URL + fname,
            **model.model_json_schema(by_alias=True, mode="validation"),
        }
        out[fname] = json.dumps(doc, indent=1, sort_keys=False) + "\n"
    return out


def write(folder: Path = SCHEMAS_DIR) -> list[Path]:
    from vftwin.storage import atomic_write_text

    written = []
    for fname, text in schema_documents().items():
        atomic_write_text(folder / fname, text)
        written.append(folder / fname)
    return written
