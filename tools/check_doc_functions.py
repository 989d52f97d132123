#!/usr/bin/env python3
"""Check that docs/model.md's DEM part (part 3) cites only code that exists.

  check_doc_functions.py [--root DIR] [--doc FILE]   check the doc
  check_doc_functions.py --selftest [--root DIR]     check that the checker
                                                    catches made-up citations

What is checked (exit 1 with FILE:LINE: messages on any failure):
- the table of section 0 ("The equations and the functions that code them"):
  every row names ONE function in backticks, defined in the file of its
  "file" column; every name in its "lanes" column is a function defined in
  dem_service/ or common/;
- every `name` in backticks in part 3 is a function defined in dem_service/
  or common/, or a name the code knows otherwise (a macro, type, field or
  variable, a scene key or value written in the code, a ctest name): a name
  the code does not hold fails;
- where prose cites a function with its file ("`name`, dem_fluid.c" or
  "`name`, dem_service/dem_walls.c"), that file holds its definition.

Standard library only. Function definitions are found by scanning the C
sources with comments, strings and preprocessor lines removed: at brace
depth 0, a '{' after "... name(...)" opens the body of function name (both
branches of an #if are scanned, so a scalar and a vector form of the same
name are both found).
"""
import argparse
import os
import re
import sys

CODE_DIRS = ("dem_service", "common")
KNOWN_DIRS = ("dem_service", "common", "flow_service", "tools", "tests")
IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
CITED = re.compile(r"`([A-Za-z_][A-Za-z0-9_]*)`")
# "`name`, file.c", "`name`, dir/file.h", "`name` in file.c", "`name` (file.c"
FILE_CITE = re.compile(r"`([A-Za-z_][A-Za-z0-9_]*)`(?:,| in| \()\s*`?((?:[\w]+/)*[\w]+\.[ch])\b")
PART3 = re.compile(r"^# Part 3\.")
PART_NEXT = re.compile(r"^# Part [4-9]\.")
MAP_HEAD = re.compile(r"^## 0\. ")


def strip_c(text):
    """C text with comments and preprocessor lines blanked (newlines kept),
    and the string literals collected apart."""
    out, strings = [], []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c in " \t":
            out.append(c)
            i += 1
            continue
        if line_start and c == "#":  # a preprocessor line, with its continuations
            j = i
            while j < n and text[j] != "\n":
                j = j + 2 if text[j] == "\\" and j + 1 < n else j + 1
            seg = text[i:j]
            out.append(re.sub(r"[^\n]", " ", seg))
            i = j
            continue
        line_start = False
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            strings.append(text[i + 1:j])
            out.append(c + " " * (j - i - 1) + c)
            i = j + 1
        else:
            if c == "\n":
                line_start = True
            out.append(c)
            i += 1
    return "".join(out), strings


def function_defs(code):
    """Names of the functions whose bodies open at brace depth 0."""
    names = []
    depth, last = 0, 0  # last: where the current top-level declaration starts
    for m in re.finditer(r"[{};]", code):
        ch = m.group()
        if ch == "{":
            if depth == 0:
                name = head_name(code[last:m.start()])
                if name:
                    names.append(name)
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0:
                last = m.end()
        elif depth == 0:
            last = m.end()
    return names


def head_name(head):
    """The function name of a declaration head "... name(params)", or None."""
    h = head.rstrip()
    if "=" in h or not h.endswith(")"):
        return None
    while h.endswith(")"):
        depth, k = 0, len(h) - 1
        while k >= 0:
            if h[k] == ")":
                depth += 1
            elif h[k] == "(":
                depth -= 1
                if depth == 0:
                    break
            k -= 1
        if k < 0:
            return None
        m = re.search(r"([A-Za-z_][A-Za-z0-9_]*)\s*$", h[:k])
        if not m:
            return None
        if m.group(1) in ("__attribute__", "__declspec"):
            h = h[:m.start()].rstrip()
            continue
        if m.group(1) in ("if", "for", "while", "switch", "return", "sizeof"):
            return None
        return m.group(1)
    return None


def index_code(root):
    """defs: function name -> set of files (relative paths) defining it;
    known: every identifier of the code, its string words and test names."""
    defs, known = {}, set()
    for top in KNOWN_DIRS:
        base = os.path.join(root, top)
        for dirpath, dirnames, files in os.walk(base):
            dirnames[:] = [x for x in dirnames if not x.startswith(".") and not x.startswith("build")]
            for f in files:
                path = os.path.join(dirpath, f)
                rel = os.path.relpath(path, root).replace(os.sep, "/")
                if f.endswith((".c", ".h")):
                    with open(path, encoding="utf-8", errors="replace") as fh:
                        text = fh.read()
                    code, strings = strip_c(text)
                    known.update(IDENT.findall(code))
                    for s in strings:
                        known.update(IDENT.findall(s))
                    # macros (the preprocessor lines were blanked above)
                    known.update(re.findall(r"^\s*#\s*define\s+([A-Za-z_]\w*)", text, re.M))
                    if top in CODE_DIRS:
                        for name in function_defs(code):
                            defs.setdefault(name, set()).add(rel)
                    if top == "tests" and f.startswith("test_") and f.endswith(".c"):
                        part = os.path.basename(dirpath)
                        known.add(part + "_" + f[len("test_"):-2])
                elif (f == "CMakeLists.txt" or f.endswith((".yaml", ".py", ".sh"))) and \
                        path != os.path.abspath(__file__):
                    with open(path, encoding="utf-8", errors="replace") as fh:
                        known.update(IDENT.findall(fh.read()))
    return defs, known


def file_holds(defs, name, cited):
    """Does the cited file (a path, or a bare file name) define name?"""
    files = defs.get(name, set())
    if "/" in cited:
        return cited in files
    return any(f.rsplit("/", 1)[-1] == cited for f in files)


def check(doc_path, lines, defs, known):
    errs = []
    try:
        start = next(i for i, l in enumerate(lines) if PART3.match(l))
    except StopIteration:
        return ["%s: no '# Part 3.' heading" % doc_path]
    end = next((i for i in range(start + 1, len(lines)) if PART_NEXT.match(lines[i])), len(lines))
    rows = 0
    in_map = False
    for i in range(start, end):
        line, no = lines[i], i + 1
        where = "%s:%d" % (doc_path, no)
        if line.startswith("## "):
            in_map = bool(MAP_HEAD.match(line))
        if in_map and line.startswith("|") and not line.startswith("| ---") and "| function |" not in line:
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip()[1:-1])]
            if len(cells) != 5:
                errs.append("%s: a row of the map needs 5 columns (law, source, function, file, lanes), "
                            "has %d" % (where, len(cells)))
                continue
            rows += 1
            fn = CITED.findall(cells[2])
            if len(fn) != 1:
                errs.append("%s: the row '%s' names %d functions; it must name one" % (where, cells[0], len(fn)))
                continue
            fn, fil = fn[0], cells[3].strip("`")
            if fn not in defs:
                errs.append("%s: `%s` is not a function defined in %s" % (where, fn, " or ".join(CODE_DIRS)))
            elif not fil:
                errs.append("%s: `%s` has no file" % (where, fn))
            elif not file_holds(defs, fn, fil):
                errs.append("%s: `%s` is not defined in %s (defined in %s)"
                            % (where, fn, fil, ", ".join(sorted(defs[fn]))))
            for ln in CITED.findall(cells[4]):
                if ln not in defs:
                    errs.append("%s: the lane form `%s` is not a function defined in %s"
                                % (where, ln, " or ".join(CODE_DIRS)))
            continue
        for name in CITED.findall(line):
            if name not in defs and name not in known:
                errs.append("%s: `%s` is cited but the code holds no such name" % (where, name))
        for name, fil in FILE_CITE.findall(line):
            if name in defs and not file_holds(defs, name, fil):
                errs.append("%s: `%s` is cited in %s, which does not define it (defined in %s)"
                            % (where, name, fil, ", ".join(sorted(defs[name]))))
    if rows == 0:
        errs.append("%s: part 3 has no map (a '## 0.' section with a table of law, source, "
                    "function, file, lanes)" % doc_path)
    return errs


def selftest(root, defs, known):
    """The real doc passes, and each kind of made-up citation is caught."""
    doc = os.path.join(root, "docs", "model.md")
    with open(doc, encoding="utf-8") as fh:
        lines = fh.read().split("\n")
    ok = True
    errs = check(doc, lines, defs, known)
    if errs:
        print("\n".join(errs))
        ok = False
    start = next(i for i, l in enumerate(lines) if PART3.match(l))
    mapi = next(i for i in range(start, len(lines)) if MAP_HEAD.match(lines[i]))
    row = next(i for i in range(mapi, len(lines)) if lines[i].startswith("| ") and "`" in lines[i])
    prose = next(i for i in range(row, len(lines)) if lines[i].startswith("## 1."))
    bad = "dem_no_such_function_xyz"
    cases = {
        "a cited name that does not exist": (prose + 1, "The law is coded by `%s`." % bad, None),
        "a map row whose function does not exist": (row, None, ("`", "`%s` `" % bad, 1)),
        "a map row with a wrong file": (row, None, ("dem_service/", "common/x", 1)),
        "a prose citation with a wrong file": (prose + 1, "(`dem_water_at`, dem_walls.c)", None),
        "a map row naming two functions": (row, None, ("| `", "| `floe_post` `", 1)),
    }
    for what, (at, insert, repl) in cases.items():
        mod = list(lines)
        if insert is not None:
            mod.insert(at, insert)
        else:
            old, new, count = repl
            mod[at] = mod[at].replace(old, new, count)
        if not check(doc, mod, defs, known):
            print("selftest: %s is not caught" % what)
            ok = False
    print("selftest: %s" % ("every case caught" if ok else "FAILED"))
    return ok


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=os.path.dirname(here))
    ap.add_argument("--doc", default=None)
    ap.add_argument("--selftest", action="store_true")
    a = ap.parse_args()
    defs, known = index_code(a.root)
    if a.selftest:
        return 0 if selftest(a.root, defs, known) else 1
    doc = a.doc or os.path.join(a.root, "docs", "model.md")
    with open(doc, encoding="utf-8") as fh:
        lines = fh.read().split("\n")
    errs = check(doc, lines, defs, known)
    for e in errs:
        print(e)
    if errs:
        print("%d citation(s) of docs/model.md part 3 do not match the code" % len(errs))
        return 1
    print("docs/model.md part 3: every cited name is in the code, every map row's function in its file")
    return 0


if __name__ == "__main__":
    sys.exit(main())
