"""An unfinished evaluation's parts: ``OUT.parts/``, a file per contender of the contexts it finished (appended as
they come, so an interrupted evaluation resumes where it stopped) and the evaluation's id.
"""

from __future__ import annotations

import json
import uuid
from pathlib import Path

from aehrl_core.domain.scenario import Scenario
from aehrl_core.evaluate.contenders import Contender
from aehrl_core.files import atomic_write

ID_FILE = "evaluation_id"  #: in ``OUT.parts/``: the id of the evaluation those parts belong to


def parts_folder(out: Path) -> Path:
    """``OUT.parts/``, beside the report ``out``."""
    return out.with_name(out.name + ".parts")


def parts_file(out: Path, contender: Contender, scenario: Scenario, seed: int) -> Path:
    """The rows ``contender`` finished, one JSON line per context, under its key (:meth:`Contender.key`)."""
    return parts_folder(out) / f"{contender.key(scenario.name, seed)}.jsonl"


def evaluation_id(out: Path) -> str:
    """This evaluation's id, kept in its parts folder while it is unfinished: a resumed evaluation has the id
    it began with, so its MLflow runs are found again (:func:`aehrl_core.evaluate.logging.log_evaluation`)."""
    path = parts_folder(out) / ID_FILE
    if path.is_file() and (text := path.read_text(encoding="utf-8").strip()):
        return text
    made = uuid.uuid4().hex
    atomic_write(path, lambda tmp: Path(tmp).write_text(made + "\n", encoding="utf-8"))
    return made


def read_parts(parts: Path) -> dict[int, dict[str, float]]:
    """The rows of the contexts an earlier, interrupted evaluation finished, by context index."""
    rows: dict[int, dict[str, float]] = {}
    if parts.exists():
        for line in parts.read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                rows[row.pop("index")] = row
    return rows


def remove_parts(out: Path, contenders: list[Contender], scenario: Scenario, seed: int) -> None:
    """The finished report replaces the contenders' parts files (and their folder, once empty)."""
    for contender in contenders:
        parts_file(out, contender, scenario, seed).unlink(missing_ok=True)
    (parts_folder(out) / ID_FILE).unlink(missing_ok=True)
    try:
        parts_folder(out).rmdir()
    except OSError:
        pass
