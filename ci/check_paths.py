#!/usr/bin/python3
"""The paths and make targets that docs and comments name must exist (ctest -R paths).

Reads the whole text of README.md, docs/*.md, plots/README.md and staging/README.md, and
the comments (and Python docstrings) of src/, plots/, ci/, bench/, cmake/, examples/,
suites/, CMakeLists.txt and the Makefile. Three kinds of reference are checked:

- a name that starts with a top-level folder of the repository (`docs/params.md`,
  `suites/paper/`, `src/learn/team.h`), resolved against the repository root; a name of
  a header or source file that starts with a folder of src/ (`learn/team.h`) may also
  resolve against src/;
- a Markdown link or image target (`[text](params.md)`), or a name that starts with
  `../`, resolved against the directory of the file that holds it: it must exist inside
  the repository (a clone has nothing beside it);
- a `make TARGET` in backticks, or at the start of a line of a fenced code block: TARGET
  must be a target of the Makefile.

Not references, by rule:
- a name holding a placeholder or a pattern: `<`, `>`, `*`, `?`, `{`, `$`, `%`, `...`,
  or a component in capitals (`results/SUITE`, `staging/NAME`);
- the value of an output option (`--out`, `-o`, `--figure`, `--trace`, `--report`):
  the command makes that path;
- anything under build/ or out/ (made by a build or a run, not in the tree);
- what a Makefile recipe writes: the value of an output option there, or that value with
  an extension (`--out results/claims` makes results/claims.md);
- a file the analysis writes before it is committed (PRODUCTS: each names the file that
  makes it, and the check fails when that file does not name it).

Prints each missing path with the file and line that names it, then "N passed, M failed";
exits 1 when any is missing. Usage: check_paths.py [REPO_ROOT]
"""
import ast
import bisect
import io
import os
import re
import sys
import tokenize

DOCS = ["README.md", "plots/README.md", "staging/README.md"]
DOC_DIRS = ["docs"]
COMMENT_DIRS = ["src", "plots", "ci", "bench", "cmake", "examples", "suites"]
COMMENT_FILES = ["Makefile", "CMakeLists.txt"]
TOP_DIRS = ["bench", "ci", "cmake", "docs", "examples", "plots", "results", "src",
            "staging", "suites", "tests"]
OUTPUT_OPTIONS = ("--out", "-o", "--figure", "--trace", "--report")
PLACEHOLDER = re.compile(r"[<>*?{}$%]|\.\.\.|(^|/)[A-Z][A-Z0-9_]*(/|$)")

# A path: letters, digits and _ . - / @ + = ~ < > * ? { } $ %; a comma only inside one
# (cell names hold commas: `sharing-4x6,lr=0.01`), never the comma that ends a clause.
PATH_CHARS = r"[A-Za-z0-9_.\-/@+=~<>*?{}$%]"
PATH_BODY = rf"(?:{PATH_CHARS}|,(?={PATH_CHARS}))*"
# Files the analysis writes, named before they exist; each with its maker.
PRODUCTS = {
    "suites/confirmatory/tuned.toml": "plots/forage_report/tuning.py",
    "suites/confirmatory/tuned-cells.toml": "plots/forage_report/tuning.py",
    # The communication study's figures, drawn once it has runs.
    "plots/out/communication": "plots/forage_report/communication_figures.py",
}
MD_LINK = re.compile(r"\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
UP_PATH = re.compile(rf"(?<![A-Za-z0-9_.\-/@+=~$(])((?:\.\./)+{PATH_BODY})")
MAKE_TARGET = re.compile(r"`make ([a-z][A-Za-z0-9_-]*)|^\s*make ([a-z][A-Za-z0-9_-]*)", re.M)
FENCE = re.compile(r"^```.*?^```", re.M | re.S)


def path_pattern(src_dirs):
    top = "|".join(TOP_DIRS)
    src = "|".join(sorted(set(src_dirs) - set(TOP_DIRS)) + ["results"])
    # Not preceded by a path character or a slash: a name after `../` is checked as a
    # relative name, and one inside an absolute path (`$PWD/build/python`) is not a
    # repository name.
    return re.compile(
        rf"(?<![A-Za-z0-9_.\-/@+=~$])((?:{top})/{PATH_BODY}|(?:{src})/{PATH_BODY}\.(?:h|cc))")


def strip_end(name):
    return name.rstrip(".,:;")


def comments_cpp(text):
    """(line, text) of every // and /* */ comment, skipping string and char literals."""
    out, i, n, line = [], 0, len(text), 1
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append((line, text[i + 2:j]))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j
            for k, part in enumerate(text[i + 2:j].split("\n")):
                out.append((line + k, part))
            line += text.count("\n", i, j)
            i = j + 2
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            end = text.find(")" + (m.group(1) if m else "") + '"', i)
            end = n if end < 0 else end
            line += text.count("\n", i, end)
            i = end + 2 + (len(m.group(1)) if m else 0)
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            i = j + 1
        else:
            i += 1
    return out


def comments_hash(text):
    """(line, text) of every # comment of a shell script, Makefile, CMake or TOML file."""
    out = []
    for number, line in enumerate(text.split("\n"), 1):
        if number == 1 and line.startswith("#!"):
            continue
        # A comment starts at a # that begins a word outside quotes (not `$#`, `${#a[@]}`);
        # these files quote simply.
        quoted, quote = False, ""
        for k, c in enumerate(line):
            if quoted:
                if c == quote:
                    quoted = False
            elif c in "\"'":
                quoted, quote = True, c
            elif c == "#" and (k == 0 or line[k - 1] in " \t"):
                out.append((number, line[k + 1:]))
                break
    return out


def comments_python(text):
    """(line, text) of every comment and docstring of a Python file."""
    out = []
    try:
        for tok in tokenize.generate_tokens(io.StringIO(text).readline):
            if tok.type == tokenize.COMMENT and not (tok.start[0] == 1 and tok.string.startswith("#!")):
                out.append((tok.start[0], tok.string[1:]))
        tree = ast.parse(text)
    except (SyntaxError, tokenize.TokenError):
        return out
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                first = body[0].lineno
                for k, part in enumerate(body[0].value.value.split("\n")):
                    out.append((first + k, part))
    return out


def is_reference(text, start, name):
    if PLACEHOLDER.search(name) or name.startswith(("build/", "out/")):
        return False
    before = text[:start].rstrip().split()
    return not (before and before[-1].lstrip("`'\"([") in OUTPUT_OPTIONS)


def recipe_outputs(root):
    """The values of output options in the Makefile's recipes (no make variables)."""
    outputs = set()
    with open(os.path.join(root, "Makefile"), encoding="utf-8") as f:
        for line in f:
            if not line.startswith("\t"):
                continue
            words = line.split()
            for option, value in zip(words, words[1:]):
                if option in OUTPUT_OPTIONS and "$" not in value:
                    outputs.add(value.rstrip("/"))
    return outputs


def exists(root, name, made):
    name = name.rstrip("/")
    if name in PRODUCTS or name in made or os.path.splitext(name)[0] in made:
        return True
    candidates = [os.path.join(root, name)]
    if name.endswith((".h", ".cc")):
        candidates.append(os.path.join(root, "src", name))
    return any(os.path.exists(c) for c in candidates)


def sources(root):
    """(relative path, [(line, text)]) of every doc and every file's comments."""
    docs = [d for d in DOCS if os.path.isfile(os.path.join(root, d))]
    for folder in DOC_DIRS:
        for name in sorted(os.listdir(os.path.join(root, folder))):
            if name.endswith(".md"):
                docs.append(f"{folder}/{name}")
    for rel in docs:
        with open(os.path.join(root, rel), encoding="utf-8") as f:
            yield rel, list(enumerate(f.read().split("\n"), 1)), True
    files = list(COMMENT_FILES)
    for folder in COMMENT_DIRS:
        for base, dirs, names in os.walk(os.path.join(root, folder)):
            dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d not in ("out", "__pycache__"))
            for name in sorted(names):
                files.append(os.path.relpath(os.path.join(base, name), root))
    for rel in files:
        path = os.path.join(root, rel)
        if rel.endswith((".h", ".cc")):
            reader = comments_cpp
        elif rel.endswith(".py"):
            reader = comments_python
        elif rel.endswith((".sh", ".toml", ".cmake")) or os.path.basename(rel) in COMMENT_FILES:
            reader = comments_hash
        else:
            continue
        with open(path, encoding="utf-8") as f:
            yield rel, reader(f.read()), False


def make_targets(root):
    """Every target the Makefile defines (rules, not variable assignments)."""
    targets = set()
    with open(os.path.join(root, "Makefile"), encoding="utf-8") as f:
        for line in f:
            m = re.match(r"^([A-Za-z0-9_.%/$()-][A-Za-z0-9_.%/$() -]*):(?!=)", line)
            if m and not line.startswith("\t"):
                targets.update(m.group(1).split())
    return targets


def inside(root, path):
    return os.path.commonpath([root, path]) == root


def scan(rel, lines, is_markdown, root, pattern, targets, made):
    """(passed, [missing]) of the references in one file's text or comments."""
    text = "\n".join(t for _, t in lines)
    starts = [0]
    for _, t in lines:
        starts.append(starts[-1] + len(t) + 1)

    def line_of(offset):
        return lines[bisect.bisect_right(starts, offset) - 1][0]

    passed, missing = 0, []
    for m in pattern.finditer(text):
        name = strip_end(m.group(1))
        if not is_reference(text, m.start(1), name):
            continue
        if exists(root, name, made):
            passed += 1
        else:
            missing.append(f"{rel}:{line_of(m.start(1))}: {name} does not exist")
    relative = [(m.start(1), "link ", m.group(1).split("#", 1)[0])
                for m in MD_LINK.finditer(text)] if is_markdown else []
    relative += [(m.start(1), "", strip_end(m.group(1))) for m in UP_PATH.finditer(text)]
    for start, kind, target in relative:
        if not target or "://" in target or target.startswith("mailto:") or \
                not is_reference(text, start, target):
            continue
        path = os.path.normpath(os.path.join(root, os.path.dirname(rel), target))
        if inside(root, path) and os.path.exists(path):
            passed += 1
        else:
            where = "does not exist" if inside(root, path) else "is outside the repository"
            missing.append(f"{rel}:{line_of(start)}: {kind}{target} {where}")
    fenced = [(m.start(), m.end()) for m in FENCE.finditer(text)] if is_markdown else []
    for m in MAKE_TARGET.finditer(text):
        if m.group(2) and not any(a <= m.start(2) < b for a, b in fenced):
            continue
        target = m.group(1) or m.group(2)
        if target in targets:
            passed += 1
        else:
            start = m.start(1) if m.group(1) else m.start(2)
            missing.append(f"{rel}:{line_of(start)}: make {target}: no such target in the Makefile")
    return passed, missing


def check_products(root):
    """A product names the file that makes it, and that file must name the product."""
    missing = []
    for product, maker in PRODUCTS.items():
        path = os.path.join(root, maker)
        if not os.path.isfile(path) or os.path.basename(product) not in open(path, encoding="utf-8").read():
            missing.append(f"ci/check_paths.py: {maker} does not make {product}")
    return missing


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                           os.path.join(os.path.dirname(__file__), ".."))
    src_dirs = [d for d in os.listdir(os.path.join(root, "src"))
                if os.path.isdir(os.path.join(root, "src", d))]
    pattern = path_pattern(src_dirs)
    targets = make_targets(root)
    made = recipe_outputs(root)
    passed, missing = 0, check_products(root)
    for rel, lines, is_doc in sources(root):
        p, m = scan(rel, lines, is_doc and rel.endswith(".md"), root, pattern, targets, made)
        passed += p
        missing += m
    for line in missing:
        print(line)
    print(f"{passed} passed, {len(missing)} failed")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
