"""Hierarchy files (docs/model.md §6): the zoo validates and is that section's table; a broken file is reported at
``file:line:col key`` with the nearest valid name; the published JSON Schema and the authoring guide
cannot drift from the code.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import json
import re
import subprocess

import pytest
import yaml
from pydantic import BaseModel

from aehrl_core.config.hierarchy import HierarchyConfig, OptionConfig, load_hierarchy
from aehrl_core.config.loader import parse_text
from aehrl_core.errors import ConfigError
from helpers import ROOT, assert_one_line_error, run_cli, validate_reports_each

ZOO = sorted((ROOT / "hierarchies").glob("*.yaml"))
EXAMPLE = ROOT / "hierarchies" / "examples" / "aehrl4_all_predecessors.yaml"
BROKEN = ROOT / "tests" / "data" / "hierarchies"
DOCS = ROOT / "docs"


@pytest.fixture(scope="module")
def plugins():
    from aehrl_core.plugins import default_plugins

    return default_plugins()


# -- the zoo is the table of docs/model.md §6 ---------------------------------------------------

GROUPS = {4: [["robot"], ["nav"], ["capture"], ["detect"]],
          3: [["robot"], ["nav", "capture"], ["detect"]],
          2: [["robot", "nav", "capture"], ["detect"]]}


def spec_row(stem: str) -> tuple[list[list[str]], list[str], list[list[int]]]:
    """The table of docs/model.md §6: ``(fields, encoder, indices of the predecessors)`` per option."""
    if stem == "atrl":
        return [["robot", "nav", "capture", "detect"]], ["cross_attention"], [[]]
    if stem == "wp1":  # not in the paper (docs/model.md §6.7): one option over every field, reading the reference plan
        return [["robot", "nav", "capture", "detect"]], ["hca"], [[]]
    family, n = stem[:-1], int(stem[-1])
    groups = GROUPS[n]
    if family == "aehrl":  # HCA with the option directly above as predecessor; the first has none
        return groups, ["cross_attention"] + ["hca"] * (n - 1), [[]] + [[o] for o in range(n - 1)]
    encoder = {"athrl": "cross_attention", "hrl": "none"}[family]
    return groups, [encoder] * n, [[] for _ in range(n)]


def test_the_zoo_is_complete():
    assert [p.stem for p in ZOO] == ["aehrl2", "aehrl3", "aehrl4", "athrl2", "athrl3", "athrl4", "atrl",
                                     "hrl2", "hrl3", "hrl4", "wp1"]


@pytest.mark.parametrize("path", ZOO, ids=lambda p: p.stem)
def test_every_zoo_hierarchy_loads_and_matches_the_spec_table(path, plugins):
    config = load_hierarchy(path, plugins=plugins)
    fields, encoders, predecessors = spec_row(path.stem)
    names = [o.name for o in config.options]
    assert config.option_fields() == fields
    assert [o.encoder.type for o in config.options] == encoders
    assert [[names.index(p) for p in o.predecessors] for o in config.options] == predecessors
    assert config.name.lower() == path.stem
    assert config.scenario == "surveillance" and config.trainer.type == "ppo"


def test_the_cli_validates_every_hierarchy_file():
    files = [p.relative_to(ROOT) for p in ZOO] + [EXAMPLE.relative_to(ROOT)]
    proc = run_cli("validate", *files, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert proc.stdout.splitlines() == [f"ok  {p}  (hierarchy)" for p in files]


def test_the_example_gives_detect_every_upper_decision(plugins, setting_a):
    from aehrl_core.models.hierarchy import build_policy

    config = load_hierarchy(EXAMPLE, plugins=plugins)
    policy = build_policy(config, setting_a, plugins, seed=0)
    detect = policy.options[3]
    assert [f.name for f in detect.predecessor_fields] == ["robot", "nav", "capture"]
    assert [f.name for f in policy.options[2].predecessor_fields] == ["nav"]
    # only detect's predecessors differ from AeHRL4's
    paper = load_hierarchy(ROOT / "hierarchies" / "aehrl4.yaml", plugins=plugins)
    assert [o.model_dump(exclude={"predecessors"}) for o in config.options] == \
        [o.model_dump(exclude={"predecessors"}) for o in paper.options]
    assert [o.predecessors for o in config.options][:3] == [o.predecessors for o in paper.options][:3]


# -- broken files: where and what ---------------------------------------------------------------

#: file -> (line, column, key path, fragments of the message)
CASES = {
    "unknown_encoder.yaml": (11, 21, "options[1].encoder.type", ["unknown encoder 'hcaa'", "did you mean 'hca'?"]),
    "unknown_field.yaml": (8, 14, "options[1].fields[0]", ["unknown decision field 'detetc'",
                                                           "did you mean 'detect'?"]),
    "field_twice.yaml": (10, 9, "options[1].fields[1]", ["field 'nav' is already filled by options[0] (robot)"]),
    "field_missing.yaml": (4, 3, "options", ["not filled by any option: capture"]),
    "predecessor_later.yaml": (10, 27, "options[1].predecessors[1]", ["'capture' comes later",
                                                                      "predecessors must come earlier"]),
    "predecessor_unknown.yaml": (11, 9, "options[1].predecessors[0]", ["'allocat' is not an option above",
                                                                       "did you mean 'allocate'?"]),
    "hca_first_option.yaml": (7, 13, "options[0].encoder.type", ["'hca' needs predecessors",
                                                                 "the first option uses cross_attention"]),
    "predecessors_cross_attention.yaml": (10, 19, "options[1].predecessors",
                                          ["encoder 'cross_attention' ignores predecessors"]),
    "bad_trainer_param.yaml": (9, 7, "trainer.lr", ["greater than 0", "(got -1)"]),
    "trainer_rule.yaml": (10, 24, "trainer.samples_per_context", ["shared baseline needs at least 2 samples"]),
    "unknown_key.yaml": (10, 5, "options[1].predecesors", ["unknown key", "did you mean 'predecessors'?"]),
    "reference_unknown.yaml": (3, 12, "reference", ["'greedyy'", "did you mean 'greedy'?"]),
    "reference_gru.yaml": (9, 13, "options[0].policy.type", ["policy 'gru' does not mark the reference's choice",
                                                             "use nar"]),
    "reference_cross_attention.yaml": (7, 21, "options[0].encoder.type", ["'cross_attention' cannot read the "
                                                                          "reference plan"]),
    "passes_without_reference.yaml": (3, 9, "passes", ["passes need a reference"]),
    "nar_without_reference.yaml": (9, 13, "options[0].policy.type", ["policy 'nar' decodes against a reference "
                                                                     "plan", "add e.g. `reference: greedy`"]),
}


def test_every_broken_file_has_a_case():
    assert sorted(p.name for p in BROKEN.glob("*.yaml")) == sorted(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_broken_file_raises_a_positioned_config_error(name, plugins):
    line, column, key, fragments = CASES[name]
    path = BROKEN / name
    with pytest.raises(ConfigError) as info:
        load_hierarchy(path, plugins=plugins)
    err = info.value
    assert (err.source, err.line, err.column, err.key) == (str(path), line, column, key)
    for fragment in fragments:
        assert fragment in err.message
    assert str(err).startswith(f"{path}:{line}:{column} {key}: ")


def test_a_policy_needs_a_reference_because_it_reads_one_not_by_its_name(plugins, monkeypatch):
    """The rule follows the policy class's ``reads_reference``: a plugin's policy that declares it is refused
    the same way, and nar without it would load."""
    monkeypatch.setattr(plugins.policies.get("nar"), "reads_reference", False)
    config = load_hierarchy(BROKEN / "nar_without_reference.yaml", plugins=plugins)
    assert config.reference is None and config.options[0].policy.type == "nar"


def cli_in_process(*args: str) -> subprocess.CompletedProcess:
    """``aehrl ARGS`` run by :func:`aehrl_core.cli.main` in this process, as a CompletedProcess.

    The same code path as the installed command minus the interpreter start and the torch import,
    which cost seconds per file; :func:`test_the_cli_reports_every_broken_file_in_its_own_line`
    runs the real command once over all the files.
    """
    from aehrl_core.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(list(args))
        except SystemExit as exc:  # argparse errors
            rc = exc.code
    return subprocess.CompletedProcess(["aehrl", *args], rc, out.getvalue(), err.getvalue())


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_cli_reports_a_broken_file_in_one_line_at_its_position(name, monkeypatch):
    line, column, key, fragments = CASES[name]
    monkeypatch.chdir(ROOT)
    proc = cli_in_process("validate", f"tests/data/hierarchies/{name}")
    where = f"aehrl validate: tests/data/hierarchies/{name}:{line}:{column} {key}: "
    assert_one_line_error(proc, where, *fragments)
    assert proc.stderr.startswith(where)
    assert proc.stdout == ""


def test_the_cli_reports_every_broken_file_in_its_own_line():
    """The installed command, one process: each bad file is one line on stderr, the others still run."""
    proc = validate_reports_each("tests/data/hierarchies", CASES, "hierarchies/aehrl4.yaml")
    assert proc.stdout == "ok  hierarchies/aehrl4.yaml  (hierarchy)\n"


def test_in_memory_documents_are_positioned_too(plugins):
    text = (ROOT / "hierarchies" / "aehrl2.yaml").read_text().replace("heads: 2}\n  - name: detect",
                                                                       "heads: 0}\n  - name: detect")
    with pytest.raises(ConfigError) as info:
        load_hierarchy(parse_text(text, "edited.yaml"), plugins=plugins)
    assert (info.value.line, info.value.key) == (9, "options[0].encoder.heads")
    with pytest.raises(ConfigError, match=r"^<hierarchy> options\[0\]\.fields: "):
        load_hierarchy({"name": "x", "options": [{"name": "a", "fields": [], "encoder": {"type": "none"}}]},
                       plugins=plugins)


# -- the published JSON Schema -----------------------------------------------------------------

def make_schema():
    found = importlib.util.spec_from_file_location("make_schema", DOCS / "make_schema.py")
    module = importlib.util.module_from_spec(found)
    found.loader.exec_module(module)
    return module


def test_the_committed_schema_is_what_the_code_generates():
    committed = (DOCS / "hierarchy.schema.json").read_text(encoding="utf-8")
    assert committed == make_schema().render(), "stale: run .venv/bin/python docs/make_schema.py"
    schema = json.loads(committed)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert schema["required"] == ["name", "options"]
    assert {k: v for k, v in schema.items() if k not in ("$schema", "title")} == \
        {k: v for k, v in HierarchyConfig.model_json_schema().items() if k != "title"}


def test_make_schema_check_flags_a_stale_file(tmp_path, capsys):
    module = make_schema()
    out = tmp_path / "schema.json"
    assert module.main(["--check", "--out", str(out)]) == 1
    assert module.main(["--out", str(out)]) == 0
    assert module.main(["--check", "--out", str(out)]) == 0
    assert out.read_text() == module.render()
    assert "up to date" in capsys.readouterr().out


def test_hierarchy_files_satisfy_the_schema_and_typos_do_not():
    import jsonschema  # in the dev extra: a missing one must fail here, not skip

    validator = jsonschema.Draft202012Validator(json.loads((DOCS / "hierarchy.schema.json").read_text()))
    for path in [*ZOO, EXAMPLE]:
        errors = list(validator.iter_errors(yaml.safe_load(path.read_text())))
        assert not errors, (path.name, errors[0].message)
    for name in ("unknown_key.yaml", "bad_trainer_param.yaml"):  # a typo'd key; trainer params are plugin-owned
        errors = list(validator.iter_errors(yaml.safe_load((BROKEN / name).read_text())))
        assert bool(errors) == (name == "unknown_key.yaml"), name


# -- the authoring guide -------------------------------------------------------------------------

def guide() -> str:
    return (DOCS / "hierarchies.md").read_text(encoding="utf-8")


def yaml_blocks(text: str) -> list[str]:
    return re.findall(r"```yaml\n(.*?)```", text, flags=re.S)


def test_every_yaml_example_in_the_guide_is_a_valid_hierarchy(plugins):
    blocks = [b for b in yaml_blocks(guide()) if "options:" in b]
    assert blocks
    for n, block in enumerate(blocks):
        load_hierarchy(parse_text(block, f"docs/hierarchies.md block {n}"), plugins=plugins)
    assert EXAMPLE.read_text() in [b for b in yaml_blocks(guide())], "the guide shows the example file verbatim"


#: the parts the core ships (an installed plugin's own parts are documented by that plugin)
BUILT_IN = {"encoders": ["hca", "cross_attention", "none"], "policies": ["gru", "nar"], "trainers": ["ppo"]}


def built_in_configs(plugins):
    for kind, names in BUILT_IN.items():
        for name in names:
            yield name, getattr(getattr(plugins, kind).get(name), "Config", None)


def test_the_guide_documents_every_part_and_key(plugins):
    text = guide()
    for name, _ in built_in_configs(plugins):
        assert f"`{name}`" in text, name
    for key in (*HierarchyConfig.model_fields, *OptionConfig.model_fields):
        assert f"`{key}`" in text, key
    for path in ZOO:
        assert f"`hierarchies/{path.name}`" in text, path.name


def documented_defaults(text: str) -> dict[str, object]:
    """``| `param` | `default` | ...`` rows of the guide's parameter tables, defaults parsed as JSON."""
    out = {}
    for name, raw in re.findall(r"^\| `(\w+)` \| `([^`]*)` \|", text, flags=re.M):
        try:
            out[name] = json.loads(raw)
        except json.JSONDecodeError:
            out[name] = raw
    return out


def test_the_guide_states_every_parameter_with_the_default_the_code_has(plugins):
    documented = documented_defaults(guide())
    for name, config in built_in_configs(plugins):
        for param, field in (config.model_fields.items() if config else ()):
            assert param in documented, (name, param)
            default = field.default.model_dump() if isinstance(field.default, BaseModel) else field.default
            assert documented[param] == default, (name, param, documented[param], default)


def test_exponent_floats_in_yaml_are_numbers(plugins):
    """PyYAML alone reads ``5e-4`` as a string; the loader reads it as YAML 1.2 and JSON do."""
    text = (ROOT / "hierarchies" / "atrl.yaml").read_text() + "  lr: 5e-4\n  entropy_coef: 1E-3\n"
    config = load_hierarchy(parse_text(text, "atrl.yaml"), plugins=plugins)
    assert (config.trainer.params["lr"], config.trainer.params["entropy_coef"]) == (5e-4, 1e-3)
    assert yaml.safe_load("lr: 5e-4") == {"lr": "5e-4"}  # the global PyYAML loader is left alone
