"""JSON Schema files of the file formats, generated from the models (docs/schemas/)."""


import json
from pathlib import Path
from typing import Any

from vftwin.schemas import FILE_SCHEMAS

DOCS_DIR = Path(__file__).resolve().parents[2] / "docs"
SCHEMAS_DIR = DOCS_DIR / "schemas"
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


def doc_tables(docs: Path = DOCS_DIR) -> dict[Path, str]:
    """Each doc holding a generated table -> its text with the table made anew (between
    `<!-- NAME: ... -->` and `<!-- end NAME -->`) from the declaration it shows."""
    from vftwin.schemas.noise_parameters import DOC_TABLES

    out: dict[Path, str] = {}
    for fname, (name, table) in DOC_TABLES.items():
        text = (docs / fname).read_text()
        head = text.index(f"<!-- {name}:")
        start = text.index("-->", head) + len("-->")
        end = text.index(f"<!-- end {name} -->", start)
        out[docs / fname] = f"{text[:start]}\n{table()}\n{text[end:]}"
    return out


def write(folder: Path = SCHEMAS_DIR, docs: Path = DOCS_DIR) -> list[Path]:
    from vftwin.storage import atomic_write_text

    written = []
    for fname, text in schema_documents().items():
        atomic_write_text(folder / fname, text)
        written.append(folder / fname)
    for path, text in doc_tables(docs).items():
        atomic_write_text(path, text)
        written.append(path)
    return written
