#!/usr/bin/env python3
"""Structure check for the Brazo workspace (issue #28); run it as `bash scripts/check_structure.sh`.

Usage: check_structure.sh [--write-debts] [ROOT]      (ROOT: a checkout, default this repository)

It reads every `.rs` file under ROOT/crates/*/src (no cargo, standard library only) and checks:

  files      a file may have at most 900 lines, not counting its inline `#[cfg(test)] mod ... { }`
             block(s); crates/*/tests, benches and examples are not checked at all.
  functions  a `fn` (free, method, trait default, nested; not in a `#[cfg(test)]` module) may
             span at most 120 lines, from the line of `fn` to the line of its closing brace.
  cycles     per crate root (lib.rs, else main.rs; any other root such as an app's main.rs is its
             own graph), the nodes are the root and its top-level modules, each standing for its
             whole subtree of files. `crate::B`, `super::B` resolving to the crate root, and (in
             the root) `B::`/`self::B::` make an edge to module B; `crate::X` for an item X goes
             to the module the root imports it from (`pub use B::{X, ..}`), else to the root.
             Every strongly connected component of more than one node is an import cycle.

It prints the longest files and functions, the cycles (with one file:line per edge to break),
then a verdict; it exits 1 on any violation, 0 otherwise.

Ratchet: ROOT/scripts/structure_debts.txt lists the violations the code already had, one a line:
    file crates/app/src/lib.rs 1200
    fn crates/sim/src/seeds.rs specs 316            (file + qualified name, not a line number)
    cycle crates/app lib share web                  (the SCC's members, sorted)
A listed debt passes while it does not grow (a file or function no longer than recorded, an SCC
with no new member); each is printed as "known debt (issue #28)". A debt that is gone or smaller
fails as "paid": edit (or regenerate) the list, so it only ever shrinks and stays true. Anything
else over a limit fails. `--write-debts` rewrites the list from the current state: for the
maintainer, after paying a debt or when knowingly accepting one.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path

FILE_LIMIT = 900
FN_LIMIT = 120
TOP_FILES = 10
TOP_FNS = 15
DEBTS_REL = "scripts/structure_debts.txt"
ISSUE = "issue #28"


# --------------------------------------------------------------------------------------------
# Lexer: Rust source -> tokens (kind, text, line); comments dropped, literals kept whole.
# kinds: "id" identifier/keyword, "p" punctuation (`::`, `->`, `=>` or one char), "lit" string,
# char or number literal, "life" lifetime or label.
# --------------------------------------------------------------------------------------------

def _is_id_start(c: str) -> bool:
    return c.isalpha() or c == "_"


def _is_id_char(c: str) -> bool:
    return c.isalnum() or c == "_"


def lex(src: str) -> list[tuple[str, str, int]]:
    toks: list[tuple[str, str, int]] = []
    i, n, line = 0, len(src), 1

    def scan_quoted(j: int) -> int:
        """src[j] is the opening '"'; return the index after the closing one (escapes skipped)."""
        j += 1
        while j < n and src[j] != '"':
            j += 2 if src[j] == "\\" else 1
        return j + 1

    def scan_raw(j: int) -> int | None:
        """src[j:] starts after an `r` prefix: `#`* `"` ... `"` `#`*; None if not a raw string."""
        k = j
        while k < n and src[k] == "#":
            k += 1
        if k >= n or src[k] != '"':
            return None
        close = '"' + "#" * (k - j)
        end = src.find(close, k + 1)
        return n if end < 0 else end + len(close)

    def scan_char(j: int) -> int | None:
        """src[j] is `'`; return the index after a char literal, None for a lifetime/label."""
        if j + 1 < n and src[j + 1] == "\\":
            k = j + 3  # the escaped character, then up to the closing quote ('\u{..}', '\x7f')
            while k < n and src[k] != "'" and src[k] != "\n":
                k += 1
            return k + 1
        if j + 2 < n and src[j + 2] == "'" and src[j + 1] != "\n":
            return j + 3
        return None

    while i < n:
        c = src[i]
        if c == "\n":
            line += 1
            i += 1
        elif c in " \t\r":
            i += 1
        elif src.startswith("//", i):
            j = src.find("\n", i)
            i = n if j < 0 else j
        elif src.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if src.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif src.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            line += src.count("\n", i, j)
            i = j
        elif _is_id_start(c):
            j = i + 1
            while j < n and _is_id_char(src[j]):
                j += 1
            word = src[i:j]
            end = None
            if j < n:
                if word in ("r", "br", "cr") and src[j] in '#"':
                    end = scan_raw(j)  # None for a raw identifier such as r#type
                elif word in ("b", "c") and src[j] == '"':
                    end = scan_quoted(j)
                elif word == "b" and src[j] == "'":
                    end = scan_char(j)
            if end is not None:
                toks.append(("lit", src[i:end], line))
                line += src.count("\n", i, end)
                i = end
            elif word == "r" and src.startswith("#", j) and j + 1 < n and _is_id_start(src[j + 1]):
                k = j + 1  # raw identifier r#name: the name is the token
                while k < n and _is_id_char(src[k]):
                    k += 1
                toks.append(("id", src[j + 1:k], line))
                i = k
            else:
                toks.append(("id", word, line))
                i = j
        elif c.isdigit():
            j = i + 1
            while j < n and _is_id_char(src[j]):
                j += 1
            toks.append(("lit", src[i:j], line))
            i = j
        elif c == '"':
            end = scan_quoted(i)
            toks.append(("lit", src[i:end], line))
            line += src.count("\n", i, end)
            i = end
        elif c == "'":
            end = scan_char(i)
            if end is not None:
                toks.append(("lit", src[i:end], line))
                i = end
            else:
                j = i + 1
                while j < n and _is_id_char(src[j]):
                    j += 1
                toks.append(("life", src[i:j], line))
                i = j
        else:
            two = src[i:i + 2]
            if two in ("::", "->", "=>"):
                toks.append(("p", two, line))
                i += 2
            else:
                toks.append(("p", c, line))
                i += 1
    return toks


# --------------------------------------------------------------------------------------------
# One pass over a file's tokens: functions, test blocks, module declarations, crate paths.
# --------------------------------------------------------------------------------------------

@dataclass
class Fn:
    file: str
    line: int
    qname: str
    length: int = 0


@dataclass
class Ref:
    """A path starting `crate::`, `super::`.., `self::` or (in a root) `B::`; where it lands is
    resolved against the module tree later."""
    line: int
    mods: tuple[str, ...]  # inline-module path inside the file at the reference
    segs: list[str]  # the segment(s) after the prefix (a `use crate::{a, b}` group gives several)
    kind: str  # "crate", "super", "self", "bare"
    supers: int = 0


@dataclass
class FileInfo:
    path: Path
    rel: str
    lines: int
    test_lines: int = 0
    fns: list[Fn] = field(default_factory=list)
    mod_decls: list[tuple[tuple[str, ...], str, bool]] = field(default_factory=list)
    inline_mods: list[str] = field(default_factory=list)  # inline modules at file top level
    refs: list[Ref] = field(default_factory=list)
    root_uses: list[tuple[bool, list[tuple[list[str], str]]]] = field(default_factory=list)
    unbalanced: bool = False  # braces did not pair up: the lexer got lost in this file


OPENERS = {"(": ")", "[": "]", "{": "}"}


def _skip_attr(toks, i):
    """toks[i] is `#` of `#[...]` or `#![...]`; return the index after it."""
    j = i + 1
    if j < len(toks) and toks[j][1] == "!":
        j += 1
    depth = 0
    while j < len(toks):
        t = toks[j][1]
        if t == "[":
            depth += 1
        elif t == "]":
            depth -= 1
            if depth == 0:
                return j + 1
        j += 1
    return j


def _is_cfg_test(toks, i, end):
    """Is the attribute toks[i:end] a `cfg` that holds only under test (`cfg(test)`,
    `cfg(all(test, ..))`)?"""
    texts = [t[1] for t in toks[i:end]]
    return "cfg" in texts[:4] and "test" in texts and "not" not in texts and "any" not in texts


def _sig_end(toks, i):
    """Scan a signature/header from toks[i] to the `{` or `;` that ends it at nesting depth 0
    (parens, brackets and angle brackets); return its index, or None."""
    depth = 0
    n = len(toks)
    while i < n:
        t = toks[i][1]
        if toks[i][0] == "p":
            if t in "([<":
                depth += 1
            elif t in ")]>":
                depth = max(0, depth - 1)
            elif depth == 0 and t in "{;":
                return i
            elif t == "{":  # a const-generic block inside <...>: skip it whole
                i = _match(toks, i)
        i += 1
    return None


def _match(toks, i):
    """toks[i] is an opener; return the index of its matching closer."""
    close = OPENERS[toks[i][1]]
    open_ = toks[i][1]
    depth = 0
    for j in range(i, len(toks)):
        t = toks[j]
        if t[0] != "p":
            continue
        if t[1] == open_:
            depth += 1
        elif t[1] == close:
            depth -= 1
            if depth == 0:
                return j
    return len(toks) - 1


def _impl_name(toks, i, end):
    """Type name of `impl ... {` with header toks[i+1:end]."""
    j = i + 1
    if j < end and toks[j][1] == "<":
        depth = 0
        while j < end:
            if toks[j][1] == "<":
                depth += 1
            elif toks[j][1] == ">":
                depth -= 1
                if depth == 0:
                    j += 1
                    break
            j += 1
    # the self type is after a depth-0 `for` (trait impls), else right here; stop at `where`
    depth, k, start = 0, j, j
    while k < end:
        t = toks[k][1]
        if t in "<([":
            depth += 1
        elif t in ">)]":
            depth -= 1
        elif depth == 0 and t == "for":
            start = k + 1
        elif depth == 0 and t == "where":
            break
        k += 1
    name = None
    k = start
    while k < end:
        kind, t, _ = toks[k]
        if t in ("&", "mut", "dyn", "const", "*") or kind == "life":
            k += 1
            continue
        if kind == "id" and t != "where":
            name = t
            if k + 1 < end and toks[k + 1][1] == "::":
                k += 2
                continue
        break
    return name or "impl"


def _use_tree(toks, i, prefix, out):
    """Parse a use tree starting at toks[i]; append (path, bound name) leaves to out; return the
    index after the tree."""
    path = list(prefix)
    n = len(toks)
    while i < n:
        kind, t, _ = toks[i]
        if t == "{":
            i += 1
            while i < n and toks[i][1] != "}":
                i = _use_tree(toks, i, path, out)
                if i < n and toks[i][1] == ",":
                    i += 1
            return i + 1
        if t == "*":
            out.append((path, "*"))
            return i + 1
        if kind == "id":
            path = path + [t]
            i += 1
            if i < n and toks[i][1] == "::":
                i += 1
                continue
            name = t
            if i + 1 < n and toks[i][1] == "as":
                name = toks[i + 1][1]
                i += 2
            if name == "self" and len(path) > 1:
                name = path[-2]
            out.append((path, name))
            return i
        return i + 1
    return i


def _group_heads(toks, i):
    """toks[i] is `{` of a use group; return the first segment of each of its trees."""
    heads = []
    j, n = i + 1, len(toks)
    expect = True
    depth = 0
    while j < n:
        t = toks[j][1]
        if t == "{":
            depth += 1
        elif t == "}":
            if depth == 0:
                break
            depth -= 1
        elif depth == 0 and t == ",":
            expect = True
        elif depth == 0 and expect and toks[j][0] == "id":
            heads.append(t)
            expect = False
        elif depth == 0 and expect and t == "*":
            expect = False
        j += 1
    return heads


def analyze(path: Path, rel: str, is_root: bool, top_mods: set[str] | None) -> FileInfo:
    src = path.read_text(encoding="utf-8", errors="replace")
    lines = src.count("\n") + (1 if src and not src.endswith("\n") else 0)
    info = FileInfo(path, rel, lines)
    toks = lex(src)
    n = len(toks)

    # pending[i]: what the `{` at token i opens: ("fn", Fn) / ("impl"|"trait"|"mod", name) /
    # ("test", start_line)
    pending: dict[int, tuple] = {}
    stack: list[tuple] = []  # one entry per open brace: ("block",) or a pending entry
    test_depth = 0
    pending_attrs_test = False  # the item being started carries #[cfg(test)]
    attr_line = None
    skip_until = -1  # tokens of a root `pub use` / `mod x;` line, not references
    counts: dict[str, int] = {}
    depth_errors = 0

    def mods_path():
        return tuple(e[1] for e in stack if e[0] == "mod")

    def scope_names():
        names = []
        for e in stack:
            if e[0] in ("impl", "trait", "mod"):
                names.append(e[1])
            elif e[0] == "fn":
                names.append(e[1].qname.rsplit("::", 1)[-1])
        return names

    i = 0
    while i < n:
        kind, t, line = toks[i]
        prev = toks[i - 1][1] if i else None
        item_pos = prev in (None, "}", ";", "{", "]")

        if t == "#" and kind == "p" and i + 1 < n and toks[i + 1][1] in ("[", "!"):
            end = _skip_attr(toks, i)
            if _is_cfg_test(toks, i, end):
                if not pending_attrs_test:
                    attr_line = line
                pending_attrs_test = True
            i = end
            continue

        if kind == "p" and t == "{":
            entry = pending.pop(i, ("block",))
            stack.append(entry)
            if entry[0] == "test":
                test_depth += 1
            i += 1
            continue
        if kind == "p" and t == "}":
            if not stack:
                depth_errors += 1
            else:
                entry = stack.pop()
                if entry[0] == "test":
                    test_depth -= 1
                    if test_depth == 0:
                        info.test_lines += line - entry[1] + 1
                elif entry[0] == "fn":
                    entry[1].length = line - entry[1].line + 1
            i += 1
            continue

        vis_or_kw = t in ("pub", "unsafe", "async", "const", "extern", "default", "crate",
                          "(", ")", "in", "self", "super") or kind == "lit"
        if kind == "id" and t == "mod" and i + 2 < n and toks[i + 1][1] == "$" \
                and toks[i + 2][0] == "id":  # `mod $name { .. }` in a macro_rules body
            pending[i + 3] = ("mod", "$" + toks[i + 2][1])
            i += 3
            continue
        if kind == "id" and t == "mod" and i + 1 < n and toks[i + 1][0] == "id":
            name = toks[i + 1][1]
            nxt = toks[i + 2][1] if i + 2 < n else ";"
            in_test = test_depth > 0 or pending_attrs_test
            if nxt == ";":
                if test_depth == 0:
                    info.mod_decls.append((mods_path(), name, in_test))
                if is_root and not stack:
                    skip_until = i + 2
            elif nxt == "{":
                if in_test:
                    pending[i + 2] = ("test", attr_line if pending_attrs_test else line)
                else:
                    pending[i + 2] = ("mod", name)
                    if not stack:
                        info.inline_mods.append(name)
            pending_attrs_test = False
            i += 2
            continue

        if kind == "id" and t == "fn" and i + 1 < n and toks[i + 1][0] == "id":
            end = _sig_end(toks, i + 2)
            if end is not None and toks[end][1] == "{" and test_depth == 0:
                name = toks[i + 1][1]
                q = "::".join(scope_names() + [name])
                counts[q] = counts.get(q, 0) + 1
                if counts[q] > 1:
                    q += f"#{counts[q]}"
                f = Fn(rel, line, q)
                info.fns.append(f)
                pending[end] = ("fn", f)
            pending_attrs_test = False
            i += 2
            continue

        if kind == "id" and t in ("impl", "trait") and (item_pos or prev in ("unsafe", "pub", ")", "auto")):
            end = _sig_end(toks, i + 1)
            if end is not None and toks[end][1] == "{":
                if t == "impl":
                    pending[end] = ("impl", _impl_name(toks, i, end))
                elif i + 1 < n and toks[i + 1][0] == "id":
                    pending[end] = ("trait", toks[i + 1][1])
            pending_attrs_test = False
            i += 1
            continue

        if kind == "id" and not vis_or_kw:
            pending_attrs_test = False  # any other item: the cfg(test) applied to it

        # root-level `use` statements of a crate root: imports (for `crate::X` resolution);
        # `pub use` lines are re-exports, not edges of the root
        if is_root and not stack and kind == "id" and t == "use" and i > skip_until:
            j = i - 1
            is_pub = False
            while j >= 0 and toks[j][1] in ("pub", "crate", "(", ")", "super", "in", "self"):
                if toks[j][1] == "pub":
                    is_pub = True
                j -= 1
            leaves: list[tuple[list[str], str]] = []
            end = _use_tree(toks, i + 1, [], leaves)
            info.root_uses.append((is_pub, leaves))
            if is_pub:
                while end < n and toks[end][1] != ";":
                    end += 1
                skip_until = end

        # paths: crate::..., super::..., self::..., and (root, top level) B::...
        if kind == "id" and test_depth == 0 and i > skip_until and i + 1 < n and toks[i + 1][1] == "::" \
                and prev != "::":
            ref = None
            mods = mods_path()
            if t == "crate":
                ref = Ref(line, mods, [], "crate")
                j = i + 2
            elif t == "super":
                k, j = 0, i
                while j + 1 < n and toks[j][1] == "super" and toks[j + 1][1] == "::":
                    k, j = k + 1, j + 2
                ref = Ref(line, mods, [], "super", k)
            elif t == "self":
                ref = Ref(line, mods, [], "self")
                j = i + 2
            elif is_root and top_mods and t in top_mods and not mods:
                ref = Ref(line, mods, [], "bare")
                j = i
            if ref is not None and j < n:
                if toks[j][1] == "{":
                    ref.segs = _group_heads(toks, j)
                elif toks[j][1] == "*":
                    ref.segs = ["*"]  # a glob of that module: an edge to it
                elif toks[j][0] == "id":
                    ref.segs = [toks[j][1]]
                if ref.segs:
                    info.refs.append(ref)
        i += 1
    info.unbalanced = bool(stack) or depth_errors > 0
    return info


# --------------------------------------------------------------------------------------------
# Workspace model: crate roots, module trees, graphs.
# --------------------------------------------------------------------------------------------

@dataclass
class Graph:
    key: str  # "crates/app", or "crates/app/src/main.rs" for a crate's second root
    root_name: str
    nodes: list[str]
    edges: dict[tuple[str, str], str]  # (a, b) -> first "file:line"


def _child_file(base: Path, name: str) -> Path | None:
    for cand in (base / f"{name}.rs", base / name / "mod.rs"):
        if cand.is_file():
            return cand
    return None


def build_graph(root: Path, root_file: Path, key: str, root_name: str,
                infos: dict[Path, FileInfo], test_files: set[Path], reached: set[Path],
                notes: list[str]) -> Graph:
    rel = lambda p: p.relative_to(root).as_posix()  # noqa: E731
    pre = analyze(root_file, rel(root_file), True, None)
    tops_decl = [name for mods, name, in_test in pre.mod_decls if not mods and not in_test]
    top_mods = set(tops_decl) | set(pre.inline_mods)
    rinfo = analyze(root_file, rel(root_file), True, top_mods)

    # root imports: name -> top-level module it comes from
    imported: dict[str, str] = {}
    for _is_pub, leaves in rinfo.root_uses:
        for path, name in leaves:
            p = [s for s in path if s not in ("crate", "self")]
            if p and p[0] in top_mods and name != "*" and len(p) > 1:
                imported.setdefault(name, p[0])

    # files of each node: (file, node, module path of the file below the root)
    members: list[tuple[Path, str, tuple[str, ...]]] = [(root_file, root_name, ())]
    reached.add(root_file)

    def walk(f: Path, modpath: tuple[str, ...], info: FileInfo):
        base = f.parent if f.name in ("mod.rs", "lib.rs", "main.rs") or f == root_file \
            else f.parent / f.stem
        for inline, name, in_test in info.mod_decls:
            child = _child_file(base.joinpath(*inline), name)
            if child is None:
                notes.append(f"{rel(f)}: `mod {name};` has no file (a #[path] attribute?)")
                continue
            if in_test:
                test_files.add(child)
                continue
            full = modpath + inline + (name,)
            node = full[0]
            members.append((child, node, full))
            reached.add(child)
            walk(child, full, infos[child])

    walk(root_file, (), rinfo)

    edges: dict[tuple[str, str], str] = {}
    for f, node, modpath in members:
        info = rinfo if f == root_file else infos[f]
        for r in info.refs:
            full = modpath + r.mods
            src_node = full[0] if full else root_name
            if r.kind == "crate":
                base: tuple[str, ...] = ()
            elif r.kind == "super":
                if r.supers > len(full):
                    continue
                base = full[:len(full) - r.supers]
            elif r.kind == "self":
                base = full
            else:  # bare `B::` in the root's top level
                base = ()
            for seg in r.segs:
                if base:
                    dst = base[0]
                elif seg in ("self", "super", "crate", "*"):
                    dst = root_name
                elif seg in top_mods:
                    dst = seg
                else:
                    dst = imported.get(seg, root_name)
                if dst != src_node:
                    edges.setdefault((src_node, dst), f"{info.rel}:{r.line}")
    nodes = [root_name] + sorted(top_mods)
    return Graph(key, root_name, nodes, edges)


def sccs(nodes: list[str], succ: dict[str, list[str]]) -> list[list[str]]:
    """Tarjan's algorithm (recursive: a graph here has a few dozen nodes)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on: set[str] = set()
    st: list[str] = []
    out: list[list[str]] = []

    def visit(v):
        index[v] = low[v] = len(index)
        st.append(v)
        on.add(v)
        for w in succ.get(v, []):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = st.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            out.append(comp)

    for v in nodes:
        if v not in index:
            visit(v)
    return out


def shortest_path(succ, a, b, allowed):
    """Nodes of a shortest path a -> ... -> b inside `allowed` (BFS), or None."""
    prev = {a: None}
    queue = [a]
    for v in queue:
        if v == b:
            path = []
            while v is not None:
                path.append(v)
                v = prev[v]
            return path[::-1]
        for w in sorted(succ.get(v, [])):
            if w in allowed and w not in prev:
                prev[w] = v
                queue.append(w)
    return None


def cycles_covering(comp, succ, root_name):
    """Simple cycles that together use every edge of the SCC: for each edge u->v, u->v plus a
    shortest path back v->u; rotated to start at the root (or the first member), deduplicated."""
    allowed = set(comp)
    seen, out = set(), []
    for u in sorted(comp, key=lambda x: (x != root_name, x)):
        for v in sorted(succ.get(u, [])):
            if v not in allowed:
                continue
            back = shortest_path(succ, v, u, allowed)
            cyc = [u] + back[:-1]  # u -> v -> ... (closes at u)
            start = root_name if root_name in cyc else min(cyc)
            k = cyc.index(start)
            cyc = cyc[k:] + cyc[:k]
            if tuple(cyc) not in seen:
                seen.add(tuple(cyc))
                out.append(cyc)
    return out


# --------------------------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------------------------

def main(argv: list[str]) -> int:
    args = [a for a in argv if not a.startswith("--")]
    flags = [a for a in argv if a.startswith("--")]
    if any(f not in ("--write-debts", "--help") for f in flags) or len(args) > 1:
        print("usage: check_structure.sh [--write-debts] [ROOT]", file=sys.stderr)
        return 2
    if "--help" in flags:
        print(__doc__)
        return 0
    write = "--write-debts" in flags
    root = Path(args[0]).resolve() if args else Path(__file__).resolve().parent.parent
    crate_dirs = sorted(p.parent for p in root.glob("crates/*/src") if p.is_dir())
    if not crate_dirs:
        print(f"check_structure: no crates/*/src under {root}", file=sys.stderr)
        return 2
    rel = lambda p: p.relative_to(root).as_posix()  # noqa: E731

    all_files = sorted(f for c in crate_dirs for f in (c / "src").rglob("*.rs"))
    infos = {f: analyze(f, rel(f), False, None) for f in all_files}

    # ---- module graphs (also finds files that only exist for tests)
    graphs: list[Graph] = []
    test_files: set[Path] = set()
    reached: set[Path] = set()
    notes: list[str] = []
    for c in crate_dirs:
        src = c / "src"
        roots = [p for p in (src / "lib.rs", src / "main.rs") if p.is_file()]
        roots += sorted(src.glob("bin/*.rs")) + sorted(src.glob("bin/*/main.rs"))
        for k, rf in enumerate(roots):
            name = "lib" if rf.name == "lib.rs" and rf.parent == src else \
                "main" if rf == src / "main.rs" else rf.relative_to(src).with_suffix("").as_posix()
            key = rel(c) if k == 0 else rel(rf)
            graphs.append(build_graph(root, rf, key, name, infos, test_files, reached, notes))
    for f in all_files:
        if infos[f].unbalanced:
            notes.append(f"{rel(f)}: braces do not pair up (lexer confused; lengths unreliable)")
        if f not in reached and f not in test_files:
            notes.append(f"{rel(f)}: not reached from any crate root (checked for length only)")

    checked = [f for f in all_files if f not in test_files]

    # ---- measurements
    file_len = {rel(f): infos[f].lines - infos[f].test_lines for f in checked}
    fns = [fn for f in checked for fn in infos[f].fns]
    cyc_found: dict[tuple[str, tuple[str, ...]], tuple[Graph, list[str], dict]] = {}
    for g in graphs:
        succ: dict[str, list[str]] = {}
        for a, b in g.edges:
            succ.setdefault(a, []).append(b)
        for comp in sccs(g.nodes, succ):
            if len(comp) > 1:
                cyc_found[(g.key, tuple(sorted(comp)))] = (g, comp, succ)

    current: dict[tuple[str, str], int] = {}  # ("file", path) / ("fn", "path qname") -> size
    for path, n in file_len.items():
        if n > FILE_LIMIT:
            current[("file", path)] = n
    for fn in fns:
        if fn.length > FN_LIMIT:
            current[("fn", f"{fn.file} {fn.qname}")] = fn.length
    cur_cycles = {(key, " ".join(mem)): set(mem) for key, mem in cyc_found}

    debts_path = root / DEBTS_REL
    if write:
        lines = [f"# Known structure violations ({ISSUE}), checked by scripts/check_structure.sh.",
                 "# The list may only shrink: a debt that grows or a new violation fails the check,",
                 "# and so does a debt that is paid or smaller but still listed. Regenerate it with",
                 "# `bash scripts/check_structure.sh --write-debts`.",
                 "# file PATH LINES | fn PATH QUALIFIED_NAME LINES | cycle CRATE MEMBERS (sorted)"]
        lines += sorted(f"file {k} {v}" for (t, k), v in current.items() if t == "file")
        lines += sorted(f"fn {k} {v}" for (t, k), v in current.items() if t == "fn")
        lines += sorted(f"cycle {key} {mem}" for key, mem in cur_cycles)
        debts_path.parent.mkdir(parents=True, exist_ok=True)
        debts_path.write_text("\n".join(lines) + "\n")
        print(f"check_structure: wrote {len(lines) - 5} debts to {rel(debts_path)}")

    # ---- the debt list
    debt_sizes: dict[tuple[str, str], int] = {}
    debt_cycles: dict[tuple[str, str], set[str]] = {}  # (crate, "a b c") -> members
    bad_lines: list[str] = []
    if debts_path.is_file():
        for no, raw in enumerate(debts_path.read_text().splitlines(), 1):
            s = raw.strip()
            if not s or s.startswith("#"):
                continue
            parts = s.split()
            try:
                if parts[0] == "file" and len(parts) == 3:
                    debt_sizes[("file", parts[1])] = int(parts[2])
                elif parts[0] == "fn" and len(parts) == 4:
                    debt_sizes[("fn", f"{parts[1]} {parts[2]}")] = int(parts[3])
                elif parts[0] == "cycle" and len(parts) >= 4:
                    debt_cycles[(parts[1], " ".join(sorted(parts[2:])))] = set(parts[2:])
                else:
                    raise ValueError
            except ValueError:
                bad_lines.append(f"{rel(debts_path)}:{no}: not a debt line: {s}")

    new: list[str] = []
    known: list[str] = []
    paid: list[str] = []

    def fmt_item(kind, k, v):
        return f"{kind} {k} {v}"

    def check_sized(kind, limit):
        for (t, k), v in sorted(current.items()):
            if t != kind:
                continue
            d = debt_sizes.get((t, k))
            if d is None:
                new.append(f"NEW: {kind} {k}: {v} lines (limit {limit})")
            elif v > d:
                new.append(f"GREW: {kind} {k}: {v} lines, recorded {d} (limit {limit})")
            elif v < d:
                paid.append(f"paid (shrank {d} -> {v} lines): update it in {DEBTS_REL}: "
                            f"{fmt_item(kind, k, d)}")
                known.append(f"{kind} {k}: {v} lines")
            else:
                known.append(f"{kind} {k}: {v} lines")
        for (t, k), d in sorted(debt_sizes.items()):
            if t == kind and (t, k) not in current:
                if kind == "file" and k in file_len:
                    now = f"now {file_len[k]} lines"
                elif kind == "fn" and any(f"{fn.file} {fn.qname}" == k for fn in fns):
                    now = "now " + str(next(fn.length for fn in fns if f"{fn.file} {fn.qname}" == k)) + " lines"
                else:
                    now = "gone"
                paid.append(f"paid ({now}): remove it from {DEBTS_REL}: {fmt_item(kind, k, d)}")

    check_sized("file", FILE_LIMIT)
    check_sized("fn", FN_LIMIT)

    for (key, mem), members in sorted(cur_cycles.items()):
        overlapping = [(dk, dm) for (dk, dm), dset in debt_cycles.items()
                       if dk == key and dset & members]
        covered = set().union(*(debt_cycles[d] for d in overlapping)) if overlapping else set()
        extra = members - covered
        label = f"cycle {key} {' '.join(sorted(members))}"
        if not overlapping:
            new.append(f"NEW: {label}")
        elif extra or len(overlapping) > 1:
            new.append(f"GREW: {label} (new members: {', '.join(sorted(extra)) or 'merged cycles'})")
        elif debt_cycles[overlapping[0]] == members:
            known.append(f"{label}: {len(members)} modules")
    for (dk, dm), dset in sorted(debt_cycles.items()):
        now = [set(m) for (k, _), m in cur_cycles.items() if k == dk and m & dset]
        if len(now) == 1 and now[0] == dset:
            continue
        if not now:
            paid.append(f"paid (no cycle left): remove it from {DEBTS_REL}: cycle {dk} {dm}")
        elif all(m <= dset for m in now):
            left = "; ".join(" ".join(sorted(m)) for m in now)
            paid.append(f"paid (shrank to {left}): update it in {DEBTS_REL}: cycle {dk} {dm}")
            known.extend(f"cycle {dk} {' '.join(sorted(m))}: {len(m)} modules" for m in now)

    # ---- report
    out = print
    width = max(len(str(v)) for v in file_len.values())
    out(f"== Files: {len(checked)} under crates/*/src, limit {FILE_LIMIT} lines "
        f"(inline #[cfg(test)] modules not counted)")
    for path, n in sorted(file_len.items(), key=lambda kv: (-kv[1], kv[0]))[:TOP_FILES]:
        mark = "  <- over" if n > FILE_LIMIT else ""
        out(f"  {n:>{width}}  {path}{mark}")
    over = sum(1 for t, _ in current if t == "file")
    out(f"  {over} over the limit")

    out(f"\n== Functions: {len(fns)} fn bodies, limit {FN_LIMIT} lines (from `fn` to its closing brace)")
    for fn in sorted(fns, key=lambda f: (-f.length, f.file, f.line))[:TOP_FNS]:
        mark = "  <- over" if fn.length > FN_LIMIT else ""
        out(f"  {fn.length:>4}  {fn.file}:{fn.line} {fn.qname}{mark}")
    over = sum(1 for t, _ in current if t == "fn")
    out(f"  {over} over the limit")

    out("\n== Import cycles between each crate's top-level modules")
    for g in graphs:
        groups = [v for (k, _), v in cyc_found.items() if k == g.key]
        verdict = f"{len(groups)} cycle group{'s' if len(groups) != 1 else ''}" if groups else "no cycle"
        out(f"  {g.key}: {len(g.nodes)} nodes, {len(g.edges)} edges, {verdict}")
        for _, comp, succ in groups:
            for cyc in cycles_covering(comp, succ, g.root_name)[:12]:
                out(f"    {g.key}: {' -> '.join(cyc + [cyc[0]])}")
                for a, b in zip(cyc, cyc[1:] + cyc[:1]):
                    out(f"        {a} -> {b}: {g.edges[(a, b)]}")
            out(f"    members: {', '.join(sorted(comp))}")
    for note in notes:
        out(f"  note: {note}")

    out(f"\n== Ratchet: {DEBTS_REL}" + ("" if debts_path.is_file() else " (missing: no known debts)"))
    for k in known:
        out(f"  known debt ({ISSUE}): {k}")
    out(f"  {len(known)} known debts remain")
    for p in paid:
        out(f"  {p}")
    for v in new:
        out(f"  {v}")
    for b in bad_lines:
        out(f"  {b}")

    failures = len(new) + len(paid) + len(bad_lines)
    if failures:
        parts = []
        if new:
            parts.append(f"{len(new)} new or grown violation{'s' if len(new) != 1 else ''}")
        if paid:
            parts.append(f"{len(paid)} paid debt{'s' if len(paid) != 1 else ''} still listed")
        if bad_lines:
            parts.append(f"{len(bad_lines)} unreadable debt line{'s' if len(bad_lines) != 1 else ''}")
        out(f"\ncheck_structure: FAIL: {', '.join(parts)}")
        return 1
    out(f"\ncheck_structure: OK: no new violation, {len(known)} known debts ({ISSUE})")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except BrokenPipeError:  # `| head`
        sys.exit(1)
