"""A small TeX subset to MathML Core, for the formulas of the docs and the atlas (no network, no
MathJax: Chromium lays MathML out itself). The subset is what the chapter's formulas need:

    K_d  K_{d}  x^n  x^{2n}  \\frac{a}{b}  \\sqrt{x}  \\max  \\cos  \\left( \\right)  \\cdot  \\le
    \\alpha ... \\omega  \\text{words}  |x|  digits  + - = , ( ) [ ]

The same text is what GitHub renders between $...$ in the Markdown files, so a formula is
written once and reads in both places. An unknown command raises ValueError: a typo fails the
build, not the page.
"""

from __future__ import annotations

import re

from shadelab.templates import escape

GREEK = {name: chr(code) for name, code in (
    ("alpha", 0x3B1), ("beta", 0x3B2), ("gamma", 0x3B3), ("delta", 0x3B4), ("epsilon", 0x3B5), ("theta", 0x3B8),
    ("lambda", 0x3BB), ("mu", 0x3BC), ("pi", 0x3C0), ("rho", 0x3C1), ("sigma", 0x3C3), ("phi", 0x3C6),
    ("omega", 0x3C9), ("Delta", 0x394))}
OPERATORS = {"cdot": "\u00b7", "times": "\u00d7", "le": "\u2264", "ge": "\u2265", "ne": "\u2260",
             "approx": "\u2248", "lvert": "|", "rvert": "|",
             "to": "\u2192", "pm": "\u00b1", "infty": "\u221e", "sum": "\u2211",
             "quad": None, ",": None}
FUNCTIONS = ("max", "min", "cos", "sin", "exp", "tan", "arccos", "ln")
TOKEN = re.compile(r"\\text\{[^}]*\}|\\[A-Za-z]+|\\,|\\\{|\\\}|\\\||[A-Za-z]|\d+(?:\.\d+)?|\S")


def _tokens(tex: str) -> list[str]:
    return TOKEN.findall(tex)


class _Parser:
    def __init__(self, tex: str):
        self.tex = tex
        self.t = _tokens(tex)
        self.k = 0

    def peek(self) -> str | None:
        return self.t[self.k] if self.k < len(self.t) else None

    def take(self) -> str:
        tok = self.t[self.k]
        self.k += 1
        return tok

    def group(self) -> str:
        """{...} as one mrow, or the next single atom."""
        if self.peek() == "{":
            self.take()
            inner = self.row(until="}")
            self.take()
            return f"<mrow>{inner}</mrow>"
        return self.atom()

    def atom(self) -> str:
        tok = self.take()
        if tok.startswith("\\text{"):         # spaces at its ends are kept (MathML would drop them)
            words = escape(tok[6:-1])
            return f"<mtext>{words.replace(' ', chr(160)) if words != words.strip() else words}</mtext>"
        if tok.startswith("\\") and len(tok) > 1 and tok[1:].isalpha():
            name = tok[1:]
            if name == "frac":
                return f"<mfrac>{self.group()}{self.group()}</mfrac>"
            if name == "sqrt":
                return f"<msqrt>{self.group()}</msqrt>"
            if name in ("left", "right"):
                return f'<mo stretchy="true">{escape(self.take().lstrip(chr(92)))}</mo>'
            if name in GREEK:
                return f"<mi>{GREEK[name]}</mi>"
            if name in FUNCTIONS:
                return f'<mi mathvariant="normal">{name}</mi>'
            if name in OPERATORS:
                sym = OPERATORS[name]
                return '<mspace width="0.8em"/>' if sym is None else f"<mo>{sym}</mo>"
            raise ValueError(f"unknown TeX command {tok} in {self.tex!r}")
        if tok == "\\,":
            return '<mspace width="0.2em"/>'
        if tok in ("\\{", "\\}", "\\|"):
            return f"<mo>{tok[1]}</mo>"
        if tok[0].isdigit():
            return f"<mn>{tok}</mn>"
        if tok.isalpha():
            return f"<mi>{tok}</mi>"
        if tok == "-":
            return "<mo>\u2212</mo>"
        if tok == "{":
            inner = self.row(until="}")
            self.take()
            return f"<mrow>{inner}</mrow>"
        if tok in "()[]":                      # a plain bracket keeps its size; \\left( \\right) stretch
            return f'<mo stretchy="false">{tok}</mo>'
        return f"<mo>{escape(tok)}</mo>"

    def row(self, until: str | None = None) -> str:
        out = []
        while self.peek() is not None and self.peek() != until:
            base = self.atom()
            sub = sup = None
            while self.peek() in ("_", "^"):
                which = self.take()
                if which == "_":
                    sub = self.group()
                else:
                    sup = self.group()
            if sub and sup:
                base = f"<msubsup>{base}{sub}{sup}</msubsup>"
            elif sub:
                base = f"<msub>{base}{sub}</msub>"
            elif sup:
                base = f"<msup>{base}{sup}</msup>"
            out.append(base)
        if until and self.peek() != until:
            raise ValueError(f"unbalanced braces in {self.tex!r}")
        return "".join(out)


def mathml(tex: str, display: bool = True) -> str:
    """<math> for a formula in the subset above; `display`: a block of its own."""
    body = _Parser(tex).row()
    mode = ' display="block"' if display else ""
    return f"<math{mode}><mrow>{body}</mrow></math>"
