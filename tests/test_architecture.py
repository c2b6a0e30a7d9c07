"""The design's never-rules (docs/design.md section 12) and the public API's README example.

``lint-imports`` checks the import-linter contracts of ``pyproject.toml`` (function-level
imports included); a copy of the package with forbidden imports added shows that the
contracts do fail. The config layer and the certificate are also checked at run time:
importing or running them loads neither CasADi nor Z3.
"""

from __future__ import annotations

import ast
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")
MAX_FUNCTION_LINES = 60
#: The functions above the limit (docs/design.md section 6), each at its length today.
LONG_FUNCTIONS = {
    "stt/certificate.py:certify": 68,
    "stt/population_claims.py:claims": 74,
    "stt/population_claims.py:report_markdown": 66,
    "stt/robustness.py:run_study": 80,
    "stt/simulator.py:simulate_batch": 215,
    "stt/synthesis.py:synthesize_adaptive": 75,
    "stt/synthesis_nlp.py:__init__": 139,
    "stt/synthesis_nlp.py:solve": 96,
}


def _lint(cwd: Path, pythonpath: Path | None = None) -> subprocess.CompletedProcess:
    env = None
    if pythonpath is not None:
        import os

        env = {**os.environ, "PYTHONPATH": str(pythonpath)}
    return subprocess.run([str(LINT_IMPORTS)], cwd=cwd, env=env, capture_output=True, text=True)


def test_the_import_contracts_hold():
    proc = _lint(REPO)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "7 kept, 0 broken" in proc.stdout


def test_the_import_contracts_catch_violations(tmp_path):
    shutil.copytree(REPO / "stt", tmp_path / "stt", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(REPO / "pyproject.toml", tmp_path)
    # One import per contract: the four never-rules, an upward import that also closes a cycle
    # (the layers and the acyclic contracts), and the logs importing the certificate.
    for module, line in (("options", "import casadi"), ("certificate", "from . import synthesis"),
                         ("effort", "from . import simulator"), ("records", "import workflow.scripts"),
                         ("task", "from . import scenario"), ("mcapread", "from . import verdicts")):
        with open(tmp_path / "stt" / f"{module}.py", "a") as f:
            f.write(f"\n{line}  # noqa\n")
    proc = _lint(tmp_path, pythonpath=tmp_path)
    assert proc.returncode != 0
    assert "0 kept, 7 broken" in proc.stdout, proc.stdout


def _modules_loaded(code: str) -> set[str]:
    proc = subprocess.run([sys.executable, "-c", code + "\nimport sys; print(' '.join(sorted(sys.modules)))"],
                          cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return set(proc.stdout.splitlines()[-1].split())


def test_importing_the_config_layer_loads_no_solver():
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", "import stt.config"], cwd=REPO,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    imported = {line.rsplit("|", 1)[-1].strip() for line in proc.stderr.splitlines() if "|" in line}
    assert "stt.config" in imported
    assert not {m for m in imported if m.split(".")[0] in ("casadi", "z3")}


def test_validating_certifying_and_simulating_load_no_solver(tmp_path):
    import stt

    scenario = stt.load_scenario(REPO / "config" / "config.yaml")
    stt.synthesize(scenario, method="das", out=tmp_path / "das.json")
    loaded = _modules_loaded(f"""
import stt
scenario = stt.load_scenario({str(REPO / 'config' / 'config.yaml')!r})
stt.certify(scenario, {str(tmp_path / 'das.json')!r})
stt.simulate(scenario, {str(tmp_path / 'das.json')!r})
""")
    assert "stt.certificate" in loaded and "stt.simulator" in loaded
    assert not {m for m in loaded if m.split(".")[0] in ("casadi", "z3") or m in ("stt.synthesis", "stt.baseline")}


def _function_lengths() -> dict[str, int]:
    out = {}
    for path in (REPO / "stt").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                out[f"{path.relative_to(REPO)}:{node.name}"] = node.end_lineno - node.lineno + 1
    return out


def test_functions_are_short():
    """Modules are split by what they are for, not by size; functions stay short: at most
    MAX_FUNCTION_LINES lines, but for the exceptions docs/design.md names (section 6), each
    held to its length today so that it can only shrink."""
    long = {name: n for name, n in _function_lengths().items()
            if n > LONG_FUNCTIONS.get(name, MAX_FUNCTION_LINES)}
    assert not long, long
    design = (REPO / "docs" / "design.md").read_text()
    assert all(name.split(":")[1] in design for name in LONG_FUNCTIONS)


def test_the_readme_example_runs(tmp_path, monkeypatch):
    text = (REPO / "README.md").read_text()
    block = re.search(r"## Scripting in Python\n.*?```python\n(.*?)```", text, re.S)
    assert block, "README has no 'Scripting in Python' example"
    code = block.group(1)
    assert len(code.strip().splitlines()) <= 6
    monkeypatch.chdir(REPO)
    namespace: dict = {}
    exec(compile(code.replace("run.mcap", str(tmp_path / "run.mcap")), "README.md", "exec"), namespace)
    assert (tmp_path / "run.mcap").is_file()
    assert namespace["certificate"].passed


@pytest.mark.parametrize("path", sorted(p.relative_to(REPO).as_posix() for p in (REPO / "stt").rglob("*.py")))
def test_references_point_to_the_design_doc(path):
    text = (REPO / path).read_text()
    assert "DESIGN.md" not in text
    for n in re.findall(r"docs/design\.md section (\d+)", text):
        assert f"\n## {n}. " in (REPO / "docs" / "design.md").read_text(), f"{path}: section {n} does not exist"


def _contract_layers() -> list[list[str]]:
    import tomllib

    doc = tomllib.loads((REPO / "pyproject.toml").read_text())
    contract = next(c for c in doc["tool"]["importlinter"]["contracts"] if c["type"] == "layers")
    return [[m.strip() for m in layer.split(":")] for layer in contract["layers"]]


def test_the_design_documents_the_layers_contract_and_every_module_is_in_it():
    layers = _contract_layers()
    text = (REPO / "docs" / "design.md").read_text()
    block = re.search(r"<!-- layers:[^\n]*-->\n```\n(.*?)```", text, re.S).group(1)
    documented = [[m.strip() for m in line[23:].split(",")] for line in block.strip().splitlines()]
    assert documented == layers
    listed = {m for layer in layers for m in layer}
    present = {p.stem for p in (REPO / "stt").glob("*.py") if p.stem != "__init__"}
    present |= {p.name for p in (REPO / "stt").iterdir() if (p / "__init__.py").is_file()}
    assert present == listed, {"not in a layer": sorted(present - listed), "gone": sorted(listed - present)}
