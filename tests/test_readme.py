"""The README's examples: its Python runs and asserts, its commands parse, its links resolve."""

import re
import shlex
from pathlib import Path

import pytest

from vine_mujoco.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
TEXT = README.read_text()


def _commands() -> list[str]:
    """Every ``vine-mujoco ...`` line of the README's bash blocks, continuations joined."""
    out = []
    for block in re.findall(r"```bash\n(.*?)```", TEXT, flags=re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = line.split("#")[0].strip()
            if line.startswith("vine-mujoco "):
                out.append(line)
    return out


def _anchor(heading: str) -> str:
    """GitHub's anchor of a markdown heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def test_readme_python_examples_run_and_their_asserts_hold():
    blocks = re.findall(r"```python\n(.*?)```", TEXT, flags=re.S)
    assert blocks, "the README shows a Python example"
    for code in blocks:
        assert "assert " in code  # an example states what it shows
        exec(compile(code, "README.md", "exec"), {"__name__": "readme"})


@pytest.mark.parametrize("line", _commands())
def test_every_readme_command_parses_with_the_real_parser(line):
    args = build_parser().parse_args(shlex.split(line)[1:])
    assert callable(args.handler)


def test_the_readme_shows_install_run_and_test_first_and_stays_short():
    assert len(_commands()) >= 15
    first = TEXT.index("```bash")
    assert all(f"make {t}" in TEXT[first : first + 400] for t in ("install", "demo", "test"))
    assert len(TEXT.split()) <= 1500


def test_every_relative_link_of_the_readme_and_the_docs_resolves():
    pages = [README, ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
    bad = []
    for page in pages:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            if re.match(r"[a-z]+:", target):
                continue  # an external address
            path, _, anchor = target.partition("#")
            file = (page.parent / path).resolve() if path else page
            if not file.exists():
                bad.append(f"{page.name}: {target}")
            elif anchor and file.suffix == ".md":
                text = file.read_text()
                headings = re.findall(r"^#+ (.*)$", text, flags=re.M)
                ids = {_anchor(h) for h in headings} | set(re.findall(r'id="([^"]+)"', text))
                if anchor not in ids:
                    bad.append(f"{page.name}: {target}")
    assert not bad, bad
