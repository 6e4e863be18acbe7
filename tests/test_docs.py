"""The documentation builds and its links hold: `mkdocs build --strict` of the site
(docs/, mkdocs.yml; the Core API page generated from this tree's docstrings), and the
README's own links and the two command blocks that .ci/run extracts from it."""
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def test_the_site_builds_strict(tmp_path):
    """A broken link or anchor, a page missing from the nav, or a module mkdocstrings
    cannot collect is a warning, and --strict makes it a failure."""
    site = tmp_path / "site"
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet",
                        "-f", str(REPO / "mkdocs.yml"), "-d", str(site)],
                       cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    api = (site / "api" / "index.html").read_text(encoding="utf-8")
    # the API page documents this tree's core, from its docstrings
    for mod in ("core", "pressure_control", "safety", "firmware", "trackers"):
        assert 'id="sorx.%s"' % mod in api, mod
    core_doc = (REPO / "shared" / "core.py").read_text(encoding="utf-8").split('"""')[1]
    first_line = core_doc.splitlines()[0].split(":")[0]
    assert first_line in api


def test_the_readme_links_resolve_and_its_command_blocks_are_first():
    text = (REPO / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```sh\n(.*?)^```$", text, flags=re.M | re.S)
    assert len(blocks) == 2, "README.md needs exactly two ```sh blocks (.ci/run runs them)"
    assert "pip install" in blocks[0] and "sorx reproduce" in blocks[0]
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
        if "://" in target:
            continue
        assert (REPO / target).exists(), "README links to a missing %s" % target
