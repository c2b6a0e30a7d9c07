"""The design's never-rules (docs/design.md section 12) and the public API's README example.

``lint-imports`` checks the import-linter contracts of ``pyproject.toml`` (function-level
imports included); a copy of the package with forbidden imports added shows that the
contracts do fail. The config layer and the certificate are also checked at run time:
importing or running them loads neither CasADi nor Z3.
"""

from __future__ import annotations

import ast
import io
import re
import shutil
import subprocess
import sys
import tokenize
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")
MAX_FUNCTION_LINES = 60
#: The functions above the limit (docs/design.md section 6), each at its length today.
LONG_FUNCTIONS = {
    "stt/certificate/all_t.py:certify": 68,
}


#: The imports inside a function (docs/design.md section 4), each keeping a heavy dependency
#: out of a light import: CasADi (the proposed NLP, the effort limit), Z3 (the baseline),
#: matplotlib (figures) or MCAP with pandas (logs). Any other in-package import is at the top.
LAZY_IMPORTS = {
    "stt/__init__.py:__getattr__",  # the API behind `import stt` (CasADi, Z3 on use)
    "stt/analysis/effort.py:effort_table",  # MCAP reader
    "stt/api.py:run_controller",  # MCAP writer
    "stt/api.py:simulate",  # MCAP writer
    "stt/cli.py:_cmd_animate",  # matplotlib, MCAP
    "stt/cli.py:_cmd_compare",  # MCAP
    "stt/cli.py:_cmd_control",  # MCAP reader (the log's dense checks)
    "stt/methods/das/method.py:synthesize",  # Z3
    "stt/methods/proposed/method.py:synthesize",  # CasADi
    "stt/methods/proposed/method.py:structure",  # CasADi (the shared NLP cache)
    "stt/studies/leaderboard/report.py:figure",  # matplotlib
    "stt/studies/leaderboard/run.py:_limit",  # CasADi (the effort limit)
    "stt/studies/population/plots.py:_panel",  # MCAP
    "stt/studies/population/plots.py:_runs",  # MCAP
    "stt/studies/sweep/__init__.py:plot_summary",  # matplotlib
    "stt/studies/sweep/run.py:plot_summary",  # matplotlib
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
    # One import per contract: the never-rules, an upward import that also closes a cycle
    # (the layers and the acyclic contracts), the logs importing the certificate (their
    # independence) and one method importing another (the methods' own layers).
    for module, line in (("methods/options", "import casadi"), ("certificate/all_t", "from ..methods.proposed import driver"),
                         ("analysis/effort", "from ..tracking import simulator"), ("tracking/records", "import workflow.scripts"),
                         ("core/task", "from ..config import scenario"), ("logs/reader", "from ..certificate import verdicts"),
                         ("methods/das/method", "from ..proposed import parts")):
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
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", "import stt.config.validate"], cwd=REPO,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    imported = {line.rsplit("|", 1)[-1].strip() for line in proc.stderr.splitlines() if "|" in line}
    assert "stt.config.validate" in imported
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
    assert "stt.certificate.all_t" in loaded and "stt.tracking.simulator" in loaded
    assert not {m for m in loaded if m.split(".")[0] in ("casadi", "z3") or m in ("stt.methods.proposed.driver", "stt.methods.das.smt")}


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
    lengths = _function_lengths()
    assert {name for name in LONG_FUNCTIONS if lengths.get(name, 0) <= MAX_FUNCTION_LINES} == set(), "stale exceptions"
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


def _contract_layers(name: str = "Layers") -> list[str]:
    import tomllib

    doc = tomllib.loads((REPO / "pyproject.toml").read_text())
    contract = next(c for c in doc["tool"]["importlinter"]["contracts"] if c["name"].startswith(name))
    return [layer.strip() for layer in contract["layers"]]


def _entries(layer: str) -> list[str]:
    return [m.strip() for m in re.split(r"[:|]", layer)]


def _package_modules(package: Path) -> list[str]:
    """The modules directly in ``package`` (its ``__init__`` when it holds more than a docstring)."""
    names = sorted(p.stem for p in package.glob("*.py") if p.stem != "__init__")
    init = package / "__init__.py"
    body = [n for n in ast.parse(init.read_text()).body if not (isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant))]
    return (["__init__"] if body else []) + names


def layer_picture() -> str:
    """The layers block of docs/design.md section 4, from the contract and the package tree."""
    labels = re.search(r'name = "Layers: ([^"]*)"', (REPO / "pyproject.toml").read_text()).group(1).split(", ")
    lines = []
    for label, layer in zip(labels, _contract_layers(), strict=True):
        lines.append(f"{label:<23}{layer}")
        for entry in _entries(layer):
            top = REPO / "stt" / entry
            if not top.is_dir():
                continue
            for package in sorted([top, *[p.parent for p in top.rglob("*/__init__.py")]]):
                rel = package.relative_to(REPO).as_posix() + "/"
                lines.append(f"    {rel:<31}{', '.join(_package_modules(package))}")
    return "\n".join(lines) + "\n"


def test_the_design_documents_the_layers_contract_and_every_module_is_in_it():
    """The picture in docs/design.md is the contract's layers with every module of stt under
    its package (so it cannot drift); every top-level module or package is in a layer."""
    text = (REPO / "docs" / "design.md").read_text()
    block = re.search(r"<!-- layers:[^\n]*-->\n```\n(.*?)```", text, re.S).group(1)
    assert block == layer_picture(), "docs/design.md section 4 should read:\n" + layer_picture()
    listed = {m for layer in _contract_layers() for m in _entries(layer)}
    present = {p.stem for p in (REPO / "stt").glob("*.py") if p.stem != "__init__"}
    present |= {p.name for p in (REPO / "stt").iterdir() if (p / "__init__.py").is_file()}
    assert present == listed, {"not in a layer": sorted(present - listed), "gone": sorted(listed - present)}
    assert {m for layer in _contract_layers("Methods") for m in _entries(layer)} == {
        p.stem if p.suffix else p.name for p in (REPO / "stt" / "methods").iterdir()
        if (p.suffix == ".py" and p.stem != "__init__") or (p / "__init__.py").is_file()}


def test_no_import_inside_a_function_dodges_a_cycle():
    """An import inside a function is allowed only for a heavy dependency kept out of a light
    import (docs/design.md section 4): every in-package one is listed here with that reason."""
    lazy = set()
    for path in (REPO / "stt").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for sub in ast.walk(node):
                    if isinstance(sub, ast.ImportFrom) and sub.level > 0:
                        lazy.add(f"{path.relative_to(REPO).as_posix()}:{node.name}")
    assert lazy <= LAZY_IMPORTS, sorted(lazy - LAZY_IMPORTS)


#: The string constants outside stt/methods/ that spell a method's name: (file, string) -> (how
#: many times, why). The first four are data of a published file format, each named once as a
#: constant. The others name the proposed method's own option keys in messages and help text (the
#: NLP's diagnosis, the sound reading's premises, the `--set` example, the `stt init` template):
#: advice about that method's section, left as it is.
METHOD_NAME_LITERALS = {
    ("stt/analysis/claims.py", "das"): (1, "BASELINE_COLUMNS: the column prefix of claim_robustness.csv (published)"),
    ("stt/analysis/claims.py", "proposed"): (1, "SUBJECT_COLUMNS: the subject's key in claim_robustness_summary.json"),
    ("stt/analysis/reproduction.py", "published_proposed_tube"): (1, "PUBLISHED_TUBE: a key of reference/paper_published.json"),
    ("stt/studies/population/claims.py", "proposed_certified"): (1, "CERTIFIED: a key of a population's claims.json"),
    ("stt/core/actuator.py", "synthesis.proposed.w_min"): (1, "a premise of the sound actuator reading: the key"),
    ("stt/core/actuator.py", "synthesis.proposed.alpha_mode"): (1, "a premise of the sound actuator reading: the key"),
    ("stt/core/task.py", "synthesis.proposed.alpha_mode"): (1, "a premise of the sound actuator reading: the key"),
    ("stt/cli.py", "synthesis.proposed.w_min=0.3"): (1, "the --set example of the help text"),
    ("stt/config/layers.py", "synthesis.proposed.w_min=0.3"): (2, "the --set example of a message and of the template"),
    ("stt/config/layers.py", "synthesis.proposed.w_min"): (1, "the stt init template's comment on S"),
    ("stt/config/layers.py", "synthesis.proposed.delta"): (1, "the stt init template's comment on y0"),
}


def _method_run_names() -> tuple[str, ...]:
    """The built-in tube methods' names and their variants' run names (``<method>-<suffix>``), longest first."""
    from stt import methods

    out = set(methods.BUILTIN)
    for name in methods.BUILTIN:
        out |= {f"{name}-{suffix}" for suffix in getattr(methods.get(name), "variants", {})}
    return tuple(sorted(out, key=len, reverse=True))


def _docstrings(tree: ast.AST) -> set[int]:
    """The ids of the docstring nodes of a module, its classes and functions."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
                out.add(id(first.value))
    return out


def method_literals(source: str, names: tuple[str, ...]) -> list[str]:
    """The names ``source`` spells in string constants (f-strings' constant parts included,
    docstrings and comments not): a constant that is a name, and every word of a constant (split at
    white space, quotes and brackets stripped) that has a name as a part between ``.``, ``_``, ``-``,
    ``/``, ``:`` (a run name, a column, a dotted config key, a path). A name alone as a word of a
    sentence is prose (the paper's words "the proposed tube") and is not counted."""
    tree = ast.parse(source)
    skip = _docstrings(tree)
    part = re.compile(r"(?:^|[._/:\-])(?:" + "|".join(map(re.escape, names)) + r")(?:$|[._/:\-])")
    out = []
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Constant) and isinstance(node.value, str)) or id(node) in skip:
            continue
        if node.value in names:
            out.append(node.value)
            continue
        words = (w.strip("`'\"()[]{},;:") for w in node.value.split())
        out += [w for w in words if w not in names and part.search(w)]
    return out


def smk_literals(source: str, names: tuple[str, ...]) -> list[str]:
    """[`method_literals`] of a Snakemake file, read with Python's tokenizer (its rules are not
    Python): every one-line string token, f-strings' ``{...}`` fields cut out; the triple-quoted
    ones are the rules' docstrings."""
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type != tokenize.STRING or tok.string.lstrip("rbfRBF").startswith(('"""', "'''")):
            continue
        body = re.sub(r"\{[^{}]*\}", " ", tok.string.lstrip("rbfRBF")[1:-1])
        out += method_literals(f"x = {body!r}", names)
    return out


def test_the_name_check_finds_names_and_not_prose():
    names = ("das-authors-0.35", "proposed", "das")
    source = '''"""Docstring: method="proposed"."""
x = {"proposed": 1, "das_u1_peak": 2, "lineStyle": "dashed", "t": "the proposed tube", "k": "set `synthesis.das.seed`"}
y = f"synthesis.das.{x}" + "das-authors-0.35" + f"{x}-sound" + "das:"  # "das" in a comment
'''
    assert sorted(method_literals(source, names)) == ["das-authors-0.35", "das_u1_peak", "proposed", "synthesis.das.",
                                                      "synthesis.das.seed"]


def test_no_method_name_is_spelt_outside_the_methods():
    """Outside stt/methods/, code names no method: it reads the comparison's roles
    (stt.methods.comparison) and what the methods declare (docs/design.md section 4); the only
    spellings are those of METHOD_NAME_LITERALS, each with its reason and count."""
    names = _method_run_names()
    found: dict[tuple[str, str], int] = {}
    for path in sorted((REPO / "stt").rglob("*.py")):
        rel = path.relative_to(REPO).as_posix()
        if rel.startswith("stt/methods/"):
            continue
        for value in method_literals(path.read_text(), names):
            found[(rel, value)] = found.get((rel, value), 0) + 1
    assert found == {k: n for k, (n, _) in METHOD_NAME_LITERALS.items()}


def test_the_workflow_names_no_method():
    """The workflow asks the comparison (SUBJECT, COMPARISON) and the methods' declarations
    (VARIANTS, STUDIED) for every tube it builds; no rule or script spells a method's name."""
    names = _method_run_names()
    assert smk_literals('x = f"{RESULTS}/logs/proposed-saturated.mcap"\n"""the proposed tube"""\n', names) == [
        "/logs/proposed-saturated.mcap"]
    found = {}
    for path in sorted((REPO / "workflow").rglob("*")):
        if path.suffix == ".smk" or path.name == "Snakefile":
            values = smk_literals(path.read_text(), names)
        elif path.suffix == ".py":
            values = method_literals(path.read_text(), names)
        else:
            continue
        if values:
            found[path.relative_to(REPO).as_posix()] = values
    assert found == {}
