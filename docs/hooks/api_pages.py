"""mkdocs hook: one API reference page per module of ``stt``, from the list below, and one
page per layer of the architecture (docs/design.md section 4, the import-linter contract).

This list is the one place that names the documented modules (and their sections in
the navigation). The build fails (``mkdocs build --strict``) when a module of the
package is missing from it or a listed module no longer exists, so a restructured
package is caught here rather than by a reader.
"""

from __future__ import annotations

import ast
import logging
import re
from pathlib import Path

from mkdocs.structure.files import File

log = logging.getLogger("mkdocs.hooks.api_pages")

PACKAGE = Path(__file__).resolve().parents[2] / "stt"

#: Navigation section (a layer of docs/design.md section 4, top to bottom) -> modules of
#: ``stt`` documented in it, named below ``stt`` (a package with code of its own by its name).
MODULES = {
    "API and entry points": ["api", "cli", "jobs", "methods"],
    "Studies": ["studies.engine", "studies.sweep", "studies.sweep.spec", "studies.sweep.run", "studies.sweep.claims", "studies.sweep.frontier",
                "studies.population.environments", "studies.population.methods", "studies.population.study",
                "studies.population.claims", "studies.population.report", "studies.population.plots", "studies.leaderboard.run",
                "studies.leaderboard.report", "studies.robustness", "studies.replay", "studies.recovery"],
    "Analysis": ["analysis.claims", "analysis.effort", "analysis.effort_limit", "analysis.compare", "analysis.plotting", "analysis.animation",
                 "analysis.report", "analysis.reproduction", "analysis.latex", "analysis.export"],
    "Logs": ["logs.writer", "logs.reader", "logs.foxglove", "logs.foxglove_layout"],
    "Certificate": ["certificate.all_t", "certificate.stages", "certificate.verdicts"],
    "Config": ["config.scenario", "config.validate", "config.schema", "config.layers", "config.overrides"],
    "Methods": ["methods.registry", "methods.options", "methods.proposed.method", "methods.proposed.driver",
                "methods.proposed.nlp", "methods.proposed.parts", "methods.proposed.stages", "methods.proposed.avoidance",
                "methods.proposed.lazy", "methods.proposed.diagnosis",
                "methods.das.method", "methods.das.smt", "methods.peers.model", "methods.peers.options",
                "methods.peers.cbf_qp", "methods.peers.nmpc", "methods.peers.realtime_stt"],
    "Tracking": ["tracking.systems", "tracking.disturbance", "tracking.control", "tracking.simulator", "tracking.records",
                 "tracking.backstepping", "tracking.stage_bounds"],
    "Core": ["core.task", "core.occupancy", "core.bernstein", "core.tube", "core.actuator", "core.separation", "core.reach_avoid",
             "core.errors", "core.names"],
    "Files": ["io.inputs", "io.atomic", "io.jsonsafe", "io.manifest", "io.progress", "io.version"],
}


def _listed() -> list[str]:
    return [m for mods in MODULES.values() for m in mods]


def _has_code(init: Path) -> bool:
    lines = [line for line in init.read_text().splitlines() if line.strip()]
    return len(lines) > 1 or not lines[0].startswith('"""')


def present() -> set[str]:
    """Every module of ``stt`` below it, and every package whose ``__init__`` holds code."""
    out = set()
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
            if not parts or not _has_code(path):
                continue
        out.add(".".join(parts))
    return out


def _slug(name: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")


def _summary(module: str) -> str:
    """The first paragraph of a module's docstring, on one line, for a table cell."""
    base = PACKAGE.joinpath(*module.split("."))
    path = base / "__init__.py" if base.is_dir() else base.with_suffix(".py")
    doc = ast.get_docstring(ast.parse(path.read_text())) or ""
    return " ".join(doc.split("\n\n")[0].split()).replace("|", "\\|")


def _layer_page(k: int) -> str:
    """The page of the ``k``-th section of :data:`MODULES`: its modules, each with its summary."""
    names = list(MODULES)
    above, below = ", ".join(names[:k]) or "none", ", ".join(names[k + 1:]) or "none"
    rows = "\n".join(f"| [`stt.{m}`](../{_page(m)}) | {_summary(m)} |" for m in MODULES[names[k]])
    return (f"# Layer: {names[k]}\n\nA module of this layer imports only from its own layer or below (`lint-imports`, "
            f"docs/design.md section 4). Above it: {above}. Below it: {below}.\n\n| module | what it holds |\n"
            f"|---|---|\n{rows}\n")


def on_config(config):
    found = present()
    listed = set(_listed())
    if found - listed:
        log.warning("stt modules missing from docs/hooks/api_pages.py MODULES: %s", ", ".join(sorted(found - listed)))
    if listed - found:
        log.warning("docs/hooks/api_pages.py MODULES names modules that do not exist: %s", sorted(listed - found))
    nav = [entry for entry in config.nav if not (isinstance(entry, dict) and "API reference" in entry)]
    nav.append({"Layers": [{name: f"layer/{_slug(name)}.md"} for name in MODULES]})
    nav.append({"API reference": [{s: [_page(m) for m in mods]} for s, mods in MODULES.items()]})
    config.nav = nav
    return config


def _page(module: str) -> str:
    return "reference/" + module.replace(".", "/") + ".md"


def on_files(files, config):
    for module in _listed():
        content = f"# `stt.{module}`\n\n::: stt.{module}\n"
        files.append(File.generated(config, _page(module), content=content))
    for k, name in enumerate(MODULES):
        files.append(File.generated(config, f"layer/{_slug(name)}.md", content=_layer_page(k)))
    return files
