"""The documentation as a newcomer meets it: a README of at most 300 lines, relative links that
lead somewhere (file and heading), every page reachable from the README or docs/index.md, every
`flexdyn.NAME` in the pages' code present in the installed module (so a renamed function cannot
linger in the docs), and a Python start that runs."""
import importlib
import os
import pathlib
import re
import subprocess
import sys
import unicodedata

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]
README = REPO / "README.md"
DOCS = REPO / "docs"
QUICKSTART = REPO / "examples" / "python" / "quickstart.py"
START_MARK = "<!-- python-start"

FENCE = re.compile(r"^(```|~~~)[^\n]*\n.*?^\1[ \t]*$", re.S | re.M)
INLINE_CODE = re.compile(r"(`+)(?:(?!\1).)+?\1", re.S)
LINK = re.compile(r"!?\[(?:[^\]\\]|\\.)*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
HTML_LINK = re.compile(r"""<(?:a|img)\b[^>]*?\b(?:href|src)\s*=\s*["']([^"']+)["']""", re.I)
HEADING = re.compile(r"^(#{1,6})[ \t]+(.+?)[ \t]*#*[ \t]*$", re.M)
NAME = re.compile(r"(?<![\w./:-])flexdyn((?:\.[A-Za-z_]\w*)+)")
FILE_SUFFIXES = {"hpp", "cpp", "h", "hxx", "txx", "pyi", "py", "md", "so", "urdf", "txt", "cmake"}  # flexdyn.hpp is a file


def pages():
    return [README] + sorted(DOCS.glob("*.md"))


def rel(path):
    return path.relative_to(REPO).as_posix()


def prose(text):
    """The text without fenced code blocks and inline code (where links are not links)."""
    return INLINE_CODE.sub("", FENCE.sub("", text))


def code(text):
    """Fenced code blocks and inline code spans."""
    return [m.group(0) for m in FENCE.finditer(text)] + [m.group(0) for m in INLINE_CODE.finditer(FENCE.sub("", text))]


def slug(heading):
    """GitHub's anchor for a heading: lower case, punctuation and markup characters dropped (the
    text inside code spans kept), spaces to hyphens."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading).lower()  # a link in a heading keeps its text
    return "".join("-" if ch == " " else ch for ch in text
                   if ch in " -_" or ch.isalnum() or unicodedata.category(ch) == "Mn")


def anchors(path):
    seen, result = {}, set()
    for m in HEADING.finditer(FENCE.sub("", path.read_text(encoding="utf-8"))):
        base = slug(m.group(2))
        n = seen.get(base, 0)
        seen[base] = n + 1
        result.add(base if n == 0 else f"{base}-{n}")
    return result


def links(path):
    """(target, line) of every relative link of a page (external links and mail addresses left out)."""
    text = prose(path.read_text(encoding="utf-8"))
    out = []
    for pattern in (LINK, HTML_LINK):
        for m in pattern.finditer(text):
            target = m.group(1)
            if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I) or target.startswith("//"):
                continue
            out.append((target, text.count("\n", 0, m.start()) + 1))
    return out


def resolve(page, target):
    """(file, anchor) that a relative link of `page` points to."""
    file_part, _, anchor = target.partition("#")
    file = page if not file_part else (page.parent / file_part).resolve()
    return file, anchor


# ---- (1) the README is short ---------------------------------------------------------------------

def test_readme_has_at_most_300_lines():
    n = len(README.read_text(encoding="utf-8").splitlines())
    assert n <= 300, f"README.md has {n} lines; the reference belongs in docs/<folder>.md (at most 300)"


# ---- (2) links lead somewhere, every page is reachable ---------------------------------------------

@pytest.mark.parametrize("page", pages(), ids=rel)
def test_relative_links_point_to_existing_files_and_headings(page):
    broken = []
    for target, line in links(page):
        file, anchor = resolve(page, target)
        if not file.exists():
            broken.append(f"{rel(page)}:{line}: {target} (no such file)")
        elif anchor and file.suffix == ".md" and anchor not in anchors(file):
            broken.append(f"{rel(page)}:{line}: {target} (no heading '#{anchor}' in {file.name})")
    assert not broken, "broken links:\n" + "\n".join(broken)


def test_every_page_is_linked_from_the_readme_or_the_index():
    def linked_from(page):
        return {resolve(page, t)[0] for t, _ in links(page)}

    index = DOCS / "index.md"
    assert index.is_file(), "docs/index.md (the map) is missing"
    assert index.resolve() in linked_from(README), "README.md does not link docs/index.md"
    reachable = linked_from(README) | linked_from(index)
    orphans = [rel(p) for p in sorted(DOCS.glob("*.md")) if p.resolve() not in reachable and p != index]
    assert not orphans, f"pages linked from neither README.md nor docs/index.md: {orphans}"


# ---- (3) every flexdyn.NAME in the docs' code exists -------------------------------------------------

def mentioned_names():
    """{dotted name after 'flexdyn.': [where]} from the code blocks and code spans of every page."""
    found = {}
    for page in pages():
        for snippet in code(page.read_text(encoding="utf-8")):
            for m in NAME.finditer(snippet):
                dotted = m.group(1)[1:]
                if dotted.split(".")[0] not in FILE_SUFFIXES:
                    found.setdefault(dotted, set()).add(rel(page))
    return found


def exists(flexdyn, dotted):
    """flexdyn.<dotted> resolves: attributes (class attributes included), or submodules that an
    import brings in (flexdyn.experiments.seed_ch7)."""
    obj, path = flexdyn, "flexdyn"
    for part in dotted.split("."):
        path += "." + part
        if hasattr(obj, part):
            obj = getattr(obj, part)
            continue
        if not isinstance(obj, type(flexdyn)):
            return False
        try:
            obj = importlib.import_module(path)
        except ImportError:
            return False
    return True


def test_every_flexdyn_name_in_the_docs_exists():
    import flexdyn

    names = mentioned_names()
    assert names, "no flexdyn.NAME found in the docs: the pattern is broken"
    missing = sorted(f"flexdyn.{n} ({', '.join(sorted(where))})" for n, where in names.items()
                     if not exists(flexdyn, n))
    assert not missing, "names the docs mention but flexdyn does not have:\n" + "\n".join(missing)


# ---- (4) the Python start runs -------------------------------------------------------------------------

def start_blocks():
    """The ```python blocks of the README that follow a <!-- python-start ... --> marker."""
    text = README.read_text(encoding="utf-8")
    blocks = []
    for m in re.finditer(re.escape(START_MARK) + r".*?-->\s*\n```python[^\n]*\n(.*?)^```", text, re.S | re.M):
        blocks.append(m.group(1))
    return blocks


def environment():
    """The environment of a child Python that imports the flexdyn these tests import."""
    import flexdyn

    env = dict(os.environ)
    package_root = str(pathlib.Path(flexdyn.__file__).absolute().parents[1])  # not resolved: a build tree links its files
    env["PYTHONPATH"] = os.pathsep.join([package_root] + [p for p in [env.get("PYTHONPATH")] if p])
    env.setdefault("MPLBACKEND", "Agg")
    return env


def test_the_readme_python_start_is_part_of_the_quickstart():
    blocks = start_blocks()
    assert blocks, f"README.md has no ```python block after a '{START_MARK} ... -->' marker"
    script = QUICKSTART.read_text(encoding="utf-8")
    for block in blocks:
        assert block.strip() in script, "the README's Python start differs from examples/python/quickstart.py"


def test_the_readme_python_start_runs():
    for block in start_blocks():
        r = subprocess.run([sys.executable, "-c", block], cwd=REPO, env=environment(), capture_output=True,
                           text=True, timeout=600)
        assert r.returncode == 0, f"the README's Python start failed:\n{r.stdout}\n{r.stderr}"


def test_the_quickstart_runs_from_the_repository_root():
    r = subprocess.run([sys.executable, str(QUICKSTART.relative_to(REPO))], cwd=REPO, env=environment(),
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"examples/python/quickstart.py failed:\n{r.stdout}\n{r.stderr}"
    assert "seed arm at q = 0" in r.stdout
