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
    "stt/population_claims.py:claims": 71,
    "stt/population_claims.py:report_markdown": 63,
    "stt/population_study.py:run_environment": 64,
    "stt/robustness.py:run_study": 85,
    "stt/simulator.py:simulate_batch": 214,
    "stt/synthesis.py:__init__": 139,
    "stt/synthesis.py:solve": 96,
    "stt/synthesis_adaptive.py:synthesize_adaptive": 75,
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
    assert "4 kept, 0 broken" in proc.stdout


def test_the_import_contracts_catch_violations(tmp_path):
    shutil.copytree(REPO / "stt", tmp_path / "stt", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(REPO / "pyproject.toml", tmp_path)
    for module, line in (("options", "import casadi"), ("certificate", "from . import synthesis"),
                         ("effort", "from . import simulator"), ("records", "import workflow.scripts")):
        with open(tmp_path / "stt" / f"{module}.py", "a") as f:
            f.write(f"\n{line}  # noqa\n")
    proc = _lint(tmp_path, pythonpath=tmp_path)
    assert proc.returncode != 0
    assert "0 kept, 4 broken" in proc.stdout, proc.stdout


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
