"""Write ``docs/hierarchy.schema.json``, the JSON Schema of hierarchy files, from the code.

The schema comes from :class:`aehrl_core.config.hierarchy.HierarchyConfig` (its structure: keys,
types, bounds, defaults). The cross-field rules (every decision field covered once, predecessors
above, known encoder types and their parameters) need the installed plugins and are checked by
``aehrl validate``, not by the schema. A test compares the committed file with :func:`render`, so
after changing the config models run

    .venv/bin/python docs/make_schema.py           # rewrite the file
    .venv/bin/python docs/make_schema.py --check   # exit 1 when the committed file is stale

Editors that speak JSON Schema (VS Code's YAML extension, any yaml-language-server client) check
and complete a hierarchy file that starts with
``# yaml-language-server: $schema=<path to docs/hierarchy.schema.json>``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

SCHEMA_PATH = Path(__file__).resolve().with_name("hierarchy.schema.json")
DIALECT = "https://json-schema.org/draft/2020-12/schema"


def hierarchy_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a hierarchy file, as pydantic generates it."""
    from aehrl_core.config.hierarchy import HierarchyConfig

    schema = HierarchyConfig.model_json_schema()
    return {"$schema": DIALECT, **schema, "title": "aehrl option hierarchy"}


def render() -> str:
    """The file's exact text: two-space indents, keys in pydantic's order, a final newline."""
    return json.dumps(hierarchy_schema(), indent=2, ensure_ascii=False) + "\n"


def write(path: Path = SCHEMA_PATH) -> bool:
    """Write the schema to ``path``; True when the file changed."""
    text = render()
    if path.exists() and path.read_text(encoding="utf-8") == text:
        return False
    path.write_text(text, encoding="utf-8")
    return True


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only report whether the committed file is stale")
    parser.add_argument("--out", type=Path, default=SCHEMA_PATH)
    args = parser.parse_args(argv)
    if args.check:
        stale = not args.out.exists() or args.out.read_text(encoding="utf-8") != render()
        print(f"{args.out}: {'stale, run docs/make_schema.py' if stale else 'up to date'}")
        return 1 if stale else 0
    print(f"{args.out}: {'written' if write(args.out) else 'unchanged'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
