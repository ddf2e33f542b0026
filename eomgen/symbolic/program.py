"""Incremental common-subexpression elimination: a straight-line program built as the derivation runs.

Every non-trivial intermediate quantity of a recursion is replaced by a temporary symbol the moment it is
created (as SymPyBotics does), so expressions never swell: each right-hand side stays a short sum of
products of earlier temporaries. Identical right-hand sides, up to sign, are hash-consed onto one temporary
(the sign test compares coefficient/term keys and never builds the negated expression). With
``share_products`` the product part of every term of a sum (``x*y`` in ``0.3*x*y``) gets its own hash-consed
temporary too, so a product repeated across right-hand sides is computed once.
"""

from __future__ import annotations

import re

import sympy as sp


def is_trivial(e: sp.Expr) -> bool:
    """Atoms, and a number times an atom, are cheaper inline than as a temporary."""
    if e.is_Atom:
        return True
    if e.is_Mul and len(e.args) == 2 and e.args[0].is_Number and e.args[1].is_Atom:
        return True
    return False


def signed_keys(e):
    """(key of e, key of −e): structural, equal exactly when the expressions are; no sympy arithmetic (negating a
    large sum in sympy costs as much as building it)."""
    if e.is_Add:
        items = [t.as_coeff_Mul() for t in e.args]
        return ("+", frozenset(items)), ("+", frozenset((-c, r) for c, r in items))
    c, r = e.as_coeff_Mul()
    return ("*", c, r), ("*", -c, r)


def _keys(e):
    """(key of e, key of −e) for the hash-consing table (an atom or function is not matched with its negation)."""
    if e.is_Add or e.is_Mul:
        return signed_keys(e)
    return ("=", e), ("*", sp.S.NegativeOne, e)


def _is_product(r) -> bool:
    """A product of at least two non-numeric factors (worth a shared temporary)."""
    return r.is_Mul and len(r.args) >= 2 and not r.args[0].is_Number


class Program:
    """An append-only list of assignments ``temporary = expression``.

    ``prefix`` names the temporaries; ``share_products`` also hash-conses the product part of each term of a
    sum (see the module docstring; off by default).
    """

    def __init__(self, prefix: str = "_x", share_products: bool = False):
        self.prefix = prefix
        self.share_products = share_products
        self.assignments: list[tuple[sp.Symbol, sp.Expr]] = []
        self._cache: dict = {}
        self.labels: list[tuple[int, str, int, list]] = []
        """Named intermediate quantities for display (:mod:`eomgen.equations`): (number of assignments made
        so far, quantity name such as ``"omega"``, body index, its entries); nothing else reads them."""

    def label(self, name: str, body: int, values) -> None:
        """Record that ``values`` (expressions over the temporaries) are quantity ``name`` of body ``body``."""
        self.labels.append((len(self.assignments), name, body, list(values)))

    def let(self, e) -> sp.Expr:
        """Return ``e`` itself if trivial, else a temporary standing for it."""
        e = sp.sympify(e)
        if is_trivial(e):
            return e
        key, neg = _keys(e)
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        hit = self._cache.get(neg)
        if hit is not None:
            return -hit
        if self.share_products:
            shared = self._share(e)
            if shared is not e:
                if is_trivial(shared):
                    self._cache[key] = shared
                    return shared
                key2, neg2 = _keys(shared)
                hit = self._cache.get(key2)
                if hit is None:
                    hit = self._cache.get(neg2)
                    hit = -hit if hit is not None else None
                if hit is not None:
                    self._cache[key] = hit
                    return hit
                sym = self._new(shared, key2)
                self._cache[key] = sym
                return sym
        return self._new(e, key)

    def _new(self, e, key):
        sym = sp.Symbol(f"{self.prefix}{len(self.assignments)}", real=True)
        self.assignments.append((sym, e))
        self._cache[key] = sym
        return sym

    def _share(self, e):
        """``e`` with the product part of each of its terms replaced by a (shared) temporary."""
        if e.is_Mul:
            c, r = e.as_coeff_Mul()
            if c is not sp.S.One and _is_product(r):
                return c * self.let(r)
            return e
        if not e.is_Add:
            return e
        changed, terms = False, []
        for t in e.args:
            c, r = t.as_coeff_Mul()
            if _is_product(r) and len(r.args) <= 3:
                terms.append(c * self.let(r))
                changed = True
            else:
                terms.append(t)
        return sp.Add(*terms) if changed else e

    def vec(self, v):
        return [self.let(x) for x in v]

    def mat(self, m):
        return [[self.let(x) for x in row] for row in m]


def eliminate_dead(assignments, outputs):
    """The assignments the ``outputs`` need, in order (a backward sweep over the straight-line program)."""
    needed = set()
    for e in outputs:
        needed |= sp.sympify(e).free_symbols
    kept = []
    for sym, rhs in reversed(assignments):
        if sym in needed:
            kept.append((sym, rhs))
            needed |= rhs.free_symbols
    return kept[::-1]


def substitute_all(assignments, exprs):
    """Back-substitute every temporary (used for closed forms and for independent checks)."""
    full: dict[sp.Symbol, sp.Expr] = {}
    for sym, rhs in assignments:
        full[sym] = rhs.xreplace(full)
    return [sp.sympify(e).xreplace(full) for e in exprs]


_SE_NAME = re.compile(r"x\d+")


def cse(exprs, symbols, backend: str = "auto"):
    """``(replacements, reduced)`` as ``sympy.cse(exprs, symbols, optimizations=None, order="none")`` returns.

    ``backend="symengine"`` (the default ``auto`` when the ``symengine`` package is installed and no input
    symbol is named like its ``x<k>`` temporaries) runs SymEngine's C++ CSE and converts only the changed
    expressions back to sympy, symbols mapped back by name with their assumptions; ``"sympy"`` is the reference.
    """
    exprs = [sp.sympify(e) for e in exprs]
    se = None
    if backend in ("auto", "symengine"):
        try:
            import symengine as se
        except ImportError:
            if backend == "symengine":
                raise
    names = {}
    for e in exprs:
        for sym in e.free_symbols:
            names[sym.name] = sym
    if se is None or backend == "sympy" or any(_SE_NAME.fullmatch(n) for n in names):
        return sp.cse(exprs, symbols=symbols, optimizations=None, order="none")
    converted = [se.sympify(e) for e in exprs]
    se_repl, se_reduced = se.cse(converted)
    back = {se.Symbol(n): sym for n, sym in names.items()}
    for s_sym, _ in se_repl:
        back[s_sym] = next(symbols)
    to_sympy = _SymEngineToSympy(back)
    repl = [(back[s_sym], to_sympy(e)) for s_sym, e in se_repl]
    reduced = [orig if new == old else to_sympy(new) for orig, old, new in zip(exprs, converted, se_reduced)]
    return repl, reduced


class _SymEngineToSympy:
    """SymEngine → sympy in one pass: symbols through ``symbols`` (SymEngine symbol → the sympy symbol with its
    assumptions), shared subtrees converted once; what it does not know goes through ``sympify``."""

    _BUILD = {"Add": sp.Add, "Mul": sp.Mul, "Pow": sp.Pow, "sin": sp.sin, "cos": sp.cos, "tan": sp.tan,
              "Abs": sp.Abs, "sign": sp.sign, "exp": sp.exp, "log": sp.log, "atan2": sp.atan2, "tanh": sp.tanh}

    def __init__(self, symbols):
        self.memo = dict(symbols)

    def __call__(self, e):
        hit = self.memo.get(e)
        if hit is None:
            args = e.args
            build = self._BUILD.get(type(e).__name__) if args else None
            if build is None:
                hit = sp.sympify(e)
                if hit.free_symbols:
                    hit = hit.xreplace({sp.Symbol(str(k)): v for k, v in self.memo.items() if k.is_Symbol})
            else:
                hit = build(*[self(a) for a in args])
            self.memo[e] = hit
        return hit
