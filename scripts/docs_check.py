#!/usr/bin/env python3
"""The checks of the project's pages (README.md, ARCHITECTURE.md, docs/**/*.md).

  docs_check.py links     every relative link and image names a file that exists, and every
                          #anchor a heading of its page (GitHub's anchor rules)
  docs_check.py examples  every fenced bash and python block runs from the repository root and
                          exits 0; every rust block runs as a doctest (build.rs hands every page
                          to rustdoc through src/docs_examples.rs) under `cargo test --doc`

A block that cannot run in CI says so in its info string, with the reason:
```bash no-ci: the reason
Every fenced block must name its language (rustdoc takes an unnamed block for Rust). Bash blocks
run with `bash -euo pipefail`, python blocks with the venv's Python (fmpy-checks/.venv), both in
the repository root, as a reader runs them after `cargo run --release -- package`; a block must
leave the checkout as it found it (outputs under the ignored target/ only).
"""

import argparse
import os
import re
import subprocess
import sys
import time
import unicodedata
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PYTHON = ROOT / "fmpy-checks/.venv/bin/python"
# The Rust blocks run as doctests of the root crate (build.rs, src/docs_examples.rs), under this cfg only:
# they need the packaged archives, which `cargo test` does not write before its doctests.
RUST_CFG = "docs_examples"
SHELLS = {"bash", "sh", "shell"}
RUNNABLE = SHELLS | {"python", "rust"}
BLOCK_TIMEOUT = 900
# Figures the pages show from a run of their blocks (README's `scripts/main.sh`): each committed
# copy must be the bytes that run wrote.
FIGURES = {"docs/figures/fig12_irms.png": "target/paper/fig12_irms.png"}


def pages(root=ROOT):
    """The pages checked: the README, the architecture and everything under docs/."""
    found = [root / "README.md", root / "ARCHITECTURE.md"]
    found += sorted((root / "docs").rglob("*.md"))
    return [p for p in found if p.is_file()]


@dataclass
class Block:
    page: Path
    line: int  # of the opening fence, 1-based
    lang: str
    no_ci: str | None  # the reason, when marked
    code: str

    def where(self, root=ROOT):
        return f"{self.page.relative_to(root)}:{self.line}"


FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})(.*)$")


def blocks(page: Path):
    """The fenced code blocks of a page, in order."""
    out, lines, i = [], page.read_text().split("\n"), 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence, info = m.groups()
        start, body, i = i + 1, [], i + 1
        while i < len(lines) and not (lines[i].strip().startswith(fence) and lines[i].strip().strip(fence[0]) == ""):
            body.append(lines[i][len(indent):] if lines[i].startswith(indent) else lines[i])
            i += 1
        i += 1
        info = info.strip()
        lang, _, rest = info.partition(" ")
        rest = rest.strip()
        no_ci = None
        if rest.startswith("no-ci"):
            no_ci = rest[len("no-ci"):].lstrip(":").strip()
        out.append(Block(page, start, lang.split(",")[0].lower(), no_ci, "\n".join(body) + "\n"))
    return out


def prose(page: Path):
    """The page's lines outside fenced blocks, with inline code spans blanked out."""
    return [(n, re.sub(r"`[^`]*`", lambda c: " " * len(c.group()), line)) for n, line in prose_raw(page)]


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: its text without markup, lower case, punctuation removed
    (but - and _), spaces as hyphens."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # links and images: their text
    text = re.sub(r"<[^>]+>", "", text).strip().lower()
    keep = []
    for ch in text:
        if ch in "-_ " or ch.isalnum() or unicodedata.category(ch).startswith("M"):
            keep.append("-" if ch == " " else ch)
    return "".join(keep)


def anchors(page: Path):
    """Every anchor a page offers: its headings' slugs (a repeated one gets -1, -2, ...) and the
    names of explicit HTML anchors."""
    seen, out = {}, set()
    for _, line in prose_raw(page):
        m = re.match(r"^(#{1,6})\s+(.*?)\s*#*\s*$", line)
        if m:
            s = slug(m.group(2))
            n = seen.get(s, 0)
            seen[s] = n + 1
            out.add(s if n == 0 else f"{s}-{n}")
        out.update(re.findall(r'<a\s+(?:name|id)="([^"]+)"', line))
    return out


def prose_raw(page: Path):
    """Lines outside fenced blocks, unaltered (headings keep their code spans)."""
    lines, fenced, fence = [], False, ""
    for n, line in enumerate(page.read_text().split("\n"), 1):
        m = FENCE.match(line)
        if m:
            if not fenced:
                fenced, fence = True, m.group(2)
                continue
            if line.strip().startswith(fence) and line.strip().strip(fence[0]) == "":
                fenced = False
                continue
        if not fenced:
            lines.append((n, line))
    return lines


LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")


def broken_links(root=ROOT):
    """(page, line, target, why) for every relative link that leads nowhere."""
    bad, cache = [], {}
    for page in pages(root):
        for n, line in prose(page):
            for target in LINK.findall(line):
                if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
                    continue
                path, _, anchor = target.partition("#")
                dest = (page.parent / path).resolve() if path else page
                if not dest.exists():
                    bad.append((page, n, target, "no such file"))
                    continue
                if anchor:
                    if dest.suffix != ".md" or not dest.is_file():
                        bad.append((page, n, target, "an anchor into a file that is not a page"))
                        continue
                    if dest not in cache:
                        cache[dest] = anchors(dest)
                    if anchor not in cache[dest]:
                        bad.append((page, n, target, f"no heading with anchor #{anchor}"))
    return bad


def unlabelled(root=ROOT):
    return [b for p in pages(root) for b in blocks(p) if not b.lang]


def cmd_links(_args) -> int:
    bad = broken_links()
    for page, n, target, why in bad:
        print(f"{page.relative_to(ROOT)}:{n}: ({target}): {why}")
    n_links = sum(len(LINK.findall(line)) for p in pages() for _, line in prose(p))
    print(f"docs_check links: {len(pages())} pages, {n_links} links, {len(bad)} broken")
    return 1 if bad else 0


def git_status():
    return subprocess.run(["git", "status", "--porcelain"], cwd=ROOT, capture_output=True,
                          text=True, check=True).stdout


def run_block(b: Block):
    if b.lang in SHELLS:
        cmd = ["bash", "-euo", "pipefail", "-c", b.code]
    else:
        cmd = [str(PYTHON), "-c", b.code]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=BLOCK_TIMEOUT)


def cmd_examples(args) -> int:
    failures, ran, skipped = [], 0, []
    missing = unlabelled()
    for b in missing:
        failures.append(f"{b.where()}: a fenced block without a language (name it: bash, python, rust, text, ...)")
    before = git_status()
    rust_blocks = 0
    for page in pages():
        for b in blocks(page):
            if b.lang not in RUNNABLE:
                continue
            if b.no_ci is not None:
                if not b.no_ci:
                    failures.append(f"{b.where()}: no-ci without a reason")
                skipped.append(b)
                continue
            if b.lang == "rust":
                rust_blocks += 1
                continue
            if args.only and args.only not in b.where():
                continue
            t0 = time.monotonic()
            try:
                r = run_block(b)
                ok, out = r.returncode == 0, r.stdout + r.stderr
            except subprocess.TimeoutExpired as e:
                ok, out = False, f"timed out after {e.timeout} s"
            dt = time.monotonic() - t0
            ran += 1
            print(f"{'ok  ' if ok else 'FAIL'} {dt:6.1f} s  {b.where()} ({b.lang})", flush=True)
            if not ok:
                failures.append(f"{b.where()}: exited non-zero:\n{b.code}\n--- output ---\n{out[-4000:]}")
    if rust_blocks and not args.only:
        t0 = time.monotonic()
        env = dict(os.environ, RUSTDOCFLAGS=f"{os.environ.get('RUSTDOCFLAGS', '')} --cfg {RUST_CFG}".strip())
        r = subprocess.run(["cargo", "test", "--release", "--locked", "--doc", "-p", "lugre-servo", "--", "docs_examples"],
                           cwd=ROOT, env=env, capture_output=True, text=True, timeout=BLOCK_TIMEOUT)
        passed = re.search(r"test result: ok\. (\d+) passed", r.stdout)
        n = int(passed.group(1)) if passed else 0
        print(f"{'ok  ' if r.returncode == 0 else 'FAIL'} {time.monotonic() - t0:6.1f} s  "
              f"{rust_blocks} rust blocks as doctests ({n} passed)", flush=True)
        if r.returncode != 0 or n != rust_blocks:
            failures.append(f"the rust blocks' doctests: {n} of {rust_blocks} passed\n{(r.stdout + r.stderr)[-4000:]}")
        ran += rust_blocks
    if not args.only:
        for shown, made in FIGURES.items():
            if (ROOT / shown).read_bytes() != (ROOT / made).read_bytes():
                failures.append(f"{shown} is not the figure the main job wrote ({made}): copy it over")
    after = git_status()
    if after != before:
        failures.append(f"the blocks changed the checkout (write under target/ only):\n{after}")
    for b in skipped:
        print(f"no-ci        {b.where()} ({b.lang}): {b.no_ci}")
    print(f"docs_check examples: {ran} blocks run, {len(skipped)} marked no-ci, {len(failures)} failures")
    for f in failures:
        print("\n" + f)
    return 1 if failures else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("links", help="relative links and anchors")
    ex = sub.add_parser("examples", help="run every bash, python and rust block")
    ex.add_argument("--only", help="run only the blocks whose page:line contains this")
    args = ap.parse_args()
    return {"links": cmd_links, "examples": cmd_examples}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
