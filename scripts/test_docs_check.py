"""The page checks of docs_check.py on a made-up tree: each kind of broken link is found, and
nothing else; the anchors are GitHub's; blocks, languages and no-ci reasons are read right."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import docs_check  # noqa: E402


def write(root, name, text):
    p = root / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text)
    return p


def test_slugs_follow_githubs_rules():
    assert docs_check.slug("FMI 3.0: what the archives offer and leave out") == \
        "fmi-30-what-the-archives-offer-and-leave-out"
    assert docs_check.slug("Real-time stepping (`hil`)") == "real-time-stepping-hil"
    assert docs_check.slug("Case VI: a mass estimator that converges") == "case-vi-a-mass-estimator-that-converges"
    assert docs_check.slug("The [spec](x.md) of `study_run`") == "the-spec-of-study_run"


def test_broken_links_and_anchors_are_found_and_only_they(tmp_path):
    write(tmp_path, "README.md", "\n".join([
        "# Title",
        "[ok](docs/a.md) [ok anchor](docs/a.md#second-part) [ok repeat](docs/a.md#notes-1)",
        "[no file](docs/missing.md) [no anchor](docs/a.md#nowhere) ![img](docs/fig.png)",
        "[web](https://example.org/x#y) `[in code](nothing.md)` [self](#title)",
        "```text", "[in a block](nothing-either.md)", "# not a heading", "```",
        "[not a heading](#not-a-heading)",
    ]))
    write(tmp_path, "docs/a.md", "# A\n\n## Second part\n\n## Notes\n\n## Notes\n\n[back](../README.md#title)\n")
    bad = [(p.name, n, t) for p, n, t, _ in docs_check.broken_links(tmp_path)]
    assert bad == [("README.md", 3, "docs/missing.md"), ("README.md", 3, "docs/a.md#nowhere"),
                   ("README.md", 3, "docs/fig.png"), ("README.md", 9, "#not-a-heading")]


def test_blocks_languages_and_no_ci_reasons(tmp_path):
    page = write(tmp_path, "README.md", "\n".join([
        "```bash", "echo one", "```",
        "```python no-ci: needs a cluster", "print(1)", "```",
        "````rust", "```", "fn main() {}", "````",
        "```", "bare", "```",
    ]))
    got = [(b.line, b.lang, b.no_ci, b.code) for b in docs_check.blocks(page)]
    assert got == [(1, "bash", None, "echo one\n"), (4, "python", "needs a cluster", "print(1)\n"),
                   (7, "rust", None, "```\nfn main() {}\n"), (11, "", None, "bare\n")]
    assert [b.line for b in docs_check.unlabelled(tmp_path)] == [11]
