#!/usr/bin/env python3
"""An independent reader of exported JSGF grammars, for tests/speech.rs: PyPI `pyjsgf`
(pinned in .ci/run) parses the file, matches sentences against it and generates
sentences from its own parse tree.

    jsgf_tool.py check FILE              parse (strict: undefined rules are errors)
    jsgf_tool.py match FILE < sentences  one line per sentence: 1 matched, 0 not
    jsgf_tool.py generate FILE N SEED    up to N distinct sentences, one per line
"""
import random
import sys

import jsgf


def load(path):
    g = jsgf.parse_grammar_file(path)
    # Strict: every rule reference must resolve (pyjsgf raises GrammarError otherwise).
    def walk(e):
        if isinstance(e, jsgf.NamedRuleRef):
            e.referenced_rule
        for c in e.children:
            walk(c)
    for r in g.rules:
        walk(r.expansion)
    return g


def public_rules(g):
    return [r for r in g.rules if r.visible]


def gen(e, rnd, out, depth=0):
    if depth > 60:
        raise RecursionError("too deep")
    if isinstance(e, jsgf.Literal):
        out.extend(e.text.split())
    elif isinstance(e, jsgf.NullRef):
        pass
    elif isinstance(e, jsgf.VoidRef):
        raise ValueError("void")
    elif isinstance(e, jsgf.NamedRuleRef):
        gen(e.referenced_rule.expansion, rnd, out, depth + 1)
    elif isinstance(e, jsgf.AlternativeSet):
        gen(rnd.choice(e.children), rnd, out, depth + 1)
    elif isinstance(e, jsgf.OptionalGrouping):
        if rnd.random() < 0.5:
            for c in e.children:
                gen(c, rnd, out, depth + 1)
    elif isinstance(e, jsgf.KleeneStar):
        for _ in range(rnd.choice([0, 0, 1, 2])):
            for c in e.children:
                gen(c, rnd, out, depth + 1)
    elif isinstance(e, jsgf.Repeat):
        for _ in range(rnd.choice([1, 1, 2])):
            for c in e.children:
                gen(c, rnd, out, depth + 1)
    else:  # Sequence, RequiredGrouping and other containers: children in order
        for c in e.children:
            gen(c, rnd, out, depth + 1)


def main():
    cmd, path = sys.argv[1], sys.argv[2]
    g = load(path)
    roots = public_rules(g)
    if not roots:
        print("no public rule", file=sys.stderr)
        return 1
    if cmd == "check":
        print(f"{len(g.rules)} rules, public: {', '.join(r.name for r in roots)}")
        return 0
    if cmd == "match":
        for line in sys.stdin:
            s = line.strip()
            ok = any(r.matches(s) for r in roots)
            print("1" if ok else "0")
        return 0
    if cmd == "generate":
        n, seed = int(sys.argv[3]), int(sys.argv[4])
        rnd = random.Random(seed)
        seen = []
        have = set()
        for _ in range(n * 20):
            if len(seen) >= n:
                break
            out = []
            try:
                gen(rnd.choice(roots).expansion, rnd, out)
            except (RecursionError, ValueError):
                continue
            s = " ".join(out)
            if s and s not in have:
                have.add(s)
                seen.append(s)
        print("\n".join(seen))
        return 0
    print(f"unknown command {cmd}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
