#!/usr/bin/env python3
"""Function bodies longer than a limit, found by brace matching on C++ sources.

A body is counted from the line of its opening brace to the line of its closing brace; lambdas
and local classes inside a function count toward it. Comments, string, raw-string and character
literals and preprocessor lines are skipped, which is enough for lapar's sources (no macro opens
a brace it does not close). Exit status 1 with one line per long function, 0 when none.

  long_functions.py [--max N] [--root DIR] [--exclude PATH]... FOLDER...
      list the functions longer than N lines (default 80) in the C++ files under each FOLDER
      (a FOLDER may also be one file; paths are relative to DIR, default the current folder);
      an excluded PATH (a file or a folder) is not checked
  long_functions.py --self-test
      check that a long function in a temporary file is caught and a short one is not
"""
import argparse
import os
import re
import sys
import tempfile

EXTENSIONS = (".cpp", ".cc", ".cxx", ".h", ".hpp", ".inl")
SCOPE_HEAD = re.compile(r"^\s*(template\s*<.*>\s*)?(namespace|class|struct|union|extern)\b",
                        re.S)
OTHER_HEAD = re.compile(r"^\s*(template\s*<.*>\s*)?enum\b", re.S)
CHAR_PREFIXES = ("L", "u", "U", "u8")


def blank_literals(text):
    """`text` with comments, literals and preprocessor lines blanked; newlines are kept."""
    out = []
    i, n = 0, len(text)
    line_start = True

    def blank(segment):
        out.append(re.sub(r"[^\n]", " ", segment))

    while i < n:
        c = text[i]
        if line_start and c == "#":
            j = i
            while j < n and text[j] != "\n":
                j = j + 2 if text.startswith("\\\n", j) else j + 1
            blank(text[i:j])
            i = j
            continue
        if c == "\n":
            out.append(c)
            line_start = True
            i += 1
            continue
        if c in " \t\r":
            out.append(c)
            i += 1
            continue
        line_start = False
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            blank(text[i:j])
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            blank(text[i:j])
            i = j
        elif c == '"' and re.search(r"(^|[^\w])(u8|u|U|L)?R$", text[max(0, i - 3):i]):
            m = re.match(r'"([^()\\\s]{0,16})\(', text[i:])
            end = text.find(")" + (m.group(1) if m else "") + '"', i)
            j = n if end < 0 else end + len(m.group(1) if m else "") + 2
            out.append('"')
            blank(text[i + 1:j - 1])
            out.append('"')
            i = j
        elif c == '"' or (c == "'" and not is_digit_separator(text, i)):
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(c)
            blank(text[i + 1:j - 1])
            out.append(c)
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def is_digit_separator(text, i):
    """Whether the quote at `i` separates digits (1'000) rather than opening a character."""
    m = re.search(r"[\w.]+$", text[max(0, i - 64):i])
    if not m:
        return False
    token = m.group(0)
    return token not in CHAR_PREFIXES and token[0].isdigit()


def function_name(head):
    """The name a function head declares: the last name before its parameter list."""
    flat = re.sub(r"\s+", " ", head).strip()
    depth, cut = 0, len(flat)
    for k, ch in enumerate(flat):
        if ch == "<":
            depth += 1
        elif ch == ">" and depth > 0:
            depth -= 1
        elif ch == "(" and depth == 0:
            cut = k
            break
    names = re.findall(r"[\w:~]+(?:\s*operator\s*\S+)?|\[[^\]]*\]", flat[:cut])
    if flat[:cut].rstrip().endswith("operator()"):
        return re.findall(r"[\w:~]*operator", flat[:cut])[-1] + "()"
    return names[-1] if names else "<lambda>"


def is_member_init_brace(head, text, pos):
    """Whether the brace at `pos` initializes a member in a constructor's initializer list."""
    flat, depth = [], 0
    for ch in head:
        depth -= ch == ")"
        if depth == 0:
            flat.append(ch)
        depth += ch == "("
    flat = "".join(flat)
    if not re.search(r"\)\s*(noexcept\s*)?:(?!:)", flat):
        return False
    before = text[:pos].rstrip()
    return bool(before) and (before[-1].isalnum() or before[-1] in "_>")


def long_functions(path, limit):
    """(line, name, length) of each function body in `path` longer than `limit` lines."""
    with open(path, encoding="utf-8", errors="replace") as f:
        text = blank_literals(f.read())
    found = []
    scopes = []  # per open brace: "scope", "other" or ("function", open line, name)
    head_start = 0
    i, n = 0, len(text)
    line = 1
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
        elif c == ";" and (not scopes or scopes[-1] == "scope"):
            head_start = i + 1
        elif c == "{" and (not scopes or scopes[-1] == "scope"):
            head = text[head_start:i]
            if is_member_init_brace(head, text, i):
                i, line = skip_braces(text, i, line)
                continue
            if SCOPE_HEAD.match(head):
                scopes.append("scope")
            elif OTHER_HEAD.match(head) or "(" not in head or head.rstrip().endswith("="):
                scopes.append("other")
            else:
                scopes.append(("function", line, function_name(head)))
            head_start = i + 1
        elif c == "{":
            scopes.append("other")
        elif c == "}" and scopes:
            kind = scopes.pop()
            if isinstance(kind, tuple):
                length = line - kind[1] + 1
                if length > limit:
                    found.append((kind[1], kind[2], length))
            if not scopes or scopes[-1] == "scope":
                head_start = i + 1
        i += 1
    return found


def skip_braces(text, i, line):
    """The position after the brace group that opens at `i`, and the line there."""
    depth = 0
    while i < len(text):
        if text[i] == "\n":
            line += 1
        elif text[i] == "{":
            depth += 1
        elif text[i] == "}":
            depth -= 1
            if depth == 0:
                return i + 1, line
        i += 1
    return i, line


def sources(root, folders, excluded):
    for folder in folders:
        walk = os.walk(os.path.join(root, folder))
        if os.path.isfile(os.path.join(root, folder)):
            walk = [(os.path.dirname(os.path.join(root, folder)), [], [os.path.basename(folder)])]
        for dirpath, dirnames, filenames in walk:
            dirnames.sort()
            for name in sorted(filenames):
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, root).replace(os.sep, "/")
                if name.endswith(EXTENSIONS) and not any(
                        rel == e or rel.startswith(e.rstrip("/") + "/") for e in excluded):
                    yield rel


def report(root, folders, excluded, limit, out=sys.stdout):
    """Print each long function; return how many there are."""
    count = 0
    for rel in sources(root, folders, excluded):
        for line, name, length in long_functions(os.path.join(root, rel), limit):
            print(f"{rel}:{line}: {name} is {length} lines (limit {limit})", file=out)
            count += 1
    return count


SHORT = """namespace demo {
// A brace in a comment: {
const char* kText = "}}} { \\" {";
const char kBrace = '{';
struct Point { int x{0}; int y = 1'000; };
class Holder {
 public:
  Holder() : value_{2}, other_(3) {}
  int value() const { return value_; }
 private:
  int value_;
  int other_;
};
int shortOne(int a) {
  auto twice = [](int v) { return 2 * v; };
  return twice(a);
}
"""


def self_test():
    body = "".join(f"  total += {k};\n" for k in range(80))
    long_fn = ("int longOne(int total) {\n  auto add = [&](int v) {\n" + body +
               "    return v;\n  };\n  return add(total);\n}\n")
    raw = 'const char* kRaw = R"x(a { brace ) in a raw string)x";\n'
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, "lib"))
        with open(os.path.join(root, "lib", "demo.cpp"), "w") as f:
            f.write(SHORT + raw + long_fn + "}  // namespace demo\n")
        with open(os.path.join(root, "lib", "clean.cpp"), "w") as f:
            f.write(SHORT + "}  // namespace demo\n")
        found = long_functions(os.path.join(root, "lib", "demo.cpp"), 80)
        clean = report(root, ["lib"], ["lib/demo.cpp"], 80, out=open(os.devnull, "w"))
    ok = [(name, length) for _, name, length in found] == [("longOne", 86)] and clean == 0
    print("self-test:", "caught the long function" if ok else f"FAILED: found={found} "
          f"clean={clean}")
    return 0 if ok else 1


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    parser = argparse.ArgumentParser(description="List C++ function bodies over a length.")
    parser.add_argument("folders", nargs="+")
    parser.add_argument("--max", type=int, default=80, help="longest allowed body, in lines")
    parser.add_argument("--root", default=".", help="folder the paths are relative to")
    parser.add_argument("--exclude", action="append", default=[],
                        help="a file or folder (relative to --root) not checked")
    args = parser.parse_args()
    count = report(args.root, args.folders, args.exclude, args.max)
    return 1 if count else 0


if __name__ == "__main__":
    sys.exit(main())
