"""The README is a front door of at most 200 lines, and every path and
command that it and docs/ name exists (issue 30): a path whose first part
is a folder or file of the repository must be there (globs must match;
build/ is checked after the build), `./build.sh X` must be one of its
commands, and `deasim X` one of the CLI's."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from deasim.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BUILD_COMMANDS = {"build", "demo", "test", "test-fast", "bench"}
TOP = {p.name for p in ROOT.iterdir() if not p.name.startswith(".")} | {".ci"}


def named_paths(text: str) -> set[str]:
    """Backticked words and link targets that look like paths of this repository."""
    found = set(re.findall(r"`([^`\s]+)`", text)) | set(re.findall(r"\]\(([^)\s#]+)\)", text))
    paths = set()
    for token in found:
        token = token.rstrip(".,;:")
        if token.startswith(("http", "$", "-")) or "=" in token or "<" in token:  # <name>: a placeholder
            continue
        first = token.split("/", 1)[0]
        if first in TOP and ("/" in token or Path(ROOT / token).suffix):
            paths.add(token)
    return paths


def commands(text: str) -> list[list[str]]:
    """The commands of the sh code blocks, as words."""
    out = []
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = line.split("#", 1)[0].strip()
            for part in re.split(r"&&|;", line):
                words = part.split()
                if words:
                    out.append(words)
    return out


def test_the_readme_is_a_front_door():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 200
    for heading in ("## The two commands", "## Install deasim", "## From Python", "## In another FMI tool",
                    "## The FMU's interface", "## The layers", "## Where to read more"):
        assert heading in text, heading
    # every document of docs/ is reachable from it
    for doc in sorted((ROOT / "docs").glob("*.md")):
        assert f"(docs/{doc.name})" in text, f"the README does not point to docs/{doc.name}"


@pytest.mark.parametrize("doc", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_named_path_exists(doc):
    text = doc.read_text()
    base = ROOT
    missing = []
    for token in sorted(named_paths(text)):
        matches = list(base.glob(token)) if any(ch in token for ch in "*?[") else [base / token]
        if not matches or not all(m.exists() for m in matches):
            missing.append(token)
    assert missing == [], f"{doc.name} names paths that do not exist: {missing}"


@pytest.mark.parametrize("doc", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_named_command_exists(doc):
    subcommands = set(build_parser()._subparsers._group_actions[0].choices)  # type: ignore[union-attr]
    bad = []
    for words in commands(doc.read_text()):
        if words[0] == "./build.sh" and len(words) > 1 and words[1] not in BUILD_COMMANDS:
            bad.append(" ".join(words))
        deasim_at = (1 if words[0] == "deasim" else 3 if words[:3] == ["python", "-m", "deasim"] else None)
        if deasim_at is not None:
            rest = [w for w in words[deasim_at:] if not w.startswith("-")]
            if rest and rest[0] not in subcommands and not words[deasim_at].startswith("--"):
                bad.append(" ".join(words))
    assert bad == [], f"{doc.name} names commands that do not exist: {bad}"
