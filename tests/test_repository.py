"""The repository stands alone: no tracked file points outside it, and the docs it links exist."""

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def tracked_text_files():
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    for name in out.stdout.split():
        path = ROOT / name
        if path.suffix in {".png", ".pdf", ".h5"} or not path.is_file():
            continue
        try:
            yield name, path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue


def test_no_tracked_file_points_outside_the_repository():
    """No absolute path of a development machine, no sibling folder: a clone has neither."""
    parent = str(ROOT.parent)
    machine = "|".join("/" + d + "/" for d in ("work", "home", "root", "Users"))   # not literal
    bad = re.compile(r"\.\./" + "shared|" + machine + "|" + re.escape(parent + "/"))
    hits = [(name, m.group(0)) for name, text in tracked_text_files()
            for m in [bad.search(text)] if m]
    assert not hits, hits


def test_markdown_links_resolve_inside_the_repository():
    """Every relative link of the README and docs/ names a file of the repository."""
    link = re.compile(r"\]\(([^)#:]+)(?:#[^)]*)?\)")
    missing = []
    for md in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for target in link.findall(md.read_text(encoding="utf-8")):
            if target.startswith("http") or target.startswith("figures/"):
                continue        # figures/ is written by make figures
            if not (md.parent / target).exists():
                missing.append((md.name, target))
    assert not missing, missing
