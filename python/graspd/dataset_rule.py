"""The acceptance rule of a dataset (docs/dataset.md#the-spec-toml): a safe expression over
metric names, parsed with Python's ast. Only comparisons, and / or / not, numbers, true /
false and metric names are allowed; nothing is ever passed to eval."""

from __future__ import annotations

import ast
import math

from ._capi import GraspdError

_CMP = {
    ast.Lt: lambda a, b: a < b,
    ast.LtE: lambda a, b: a <= b,
    ast.Gt: lambda a, b: a > b,
    ast.GtE: lambda a, b: a >= b,
    ast.Eq: lambda a, b: a == b,
    ast.NotEq: lambda a, b: a != b,
}
_CONSTANTS = {"true": True, "false": False, "True": True, "False": False}


class Rule:
    """A compiled acceptance rule. names: {metric name: "bool" | "number"} the rule may use.
    Rule(text, names)(values) -> bool, values: {name: value or None}."""

    def __init__(self, text: str, names: dict, where: str = "evaluation.accept"):
        if not isinstance(text, str) or not text.strip():
            raise GraspdError(f"{where}: the acceptance rule must be a non-empty string")
        self.text = text
        self._where = where
        self._names = names
        try:
            tree = ast.parse(text.strip(), mode="eval")
        except SyntaxError as e:
            raise GraspdError(f"{where}: cannot parse the rule {text!r}: {e.msg}") from None
        self._tree = tree.body
        self.used = set()
        self._check(self._tree, top=True)

    # -- checking: every node allowed, every name known, bool metrics used as bools --------
    def _kind(self, node):
        """'bool' or 'number' of an operand node (a name or a constant)."""
        if isinstance(node, ast.Name):
            if node.id in _CONSTANTS:
                return "bool"
            if node.id not in self._names:
                raise GraspdError(f"{self._where}: unknown metric {node.id!r} in {self.text!r}; the chosen metrics "
                                  f"give: {', '.join(sorted(self._names))}")
            self.used.add(node.id)
            return self._names[node.id]
        if isinstance(node, ast.Constant) and isinstance(node.value, bool):
            return "bool"
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return "number"
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)) \
                and isinstance(node.operand, ast.Constant) and isinstance(node.operand.value, (int, float)) \
                and not isinstance(node.operand.value, bool):
            return "number"
        raise GraspdError(f"{self._where}: {self._what(node)} is not allowed in the rule {self.text!r} (only "
                          f"comparisons of metric names and numbers, and, or, not)")

    def _what(self, node):
        seg = ast.get_source_segment(self.text.strip(), node)
        return f"'{seg}' ({type(node).__name__})" if seg else type(node).__name__

    def _check(self, node, top=False):
        if isinstance(node, ast.BoolOp):
            for v in node.values:
                self._check(v)
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            self._check(node.operand)
        elif isinstance(node, ast.Compare):
            operands = [node.left] + list(node.comparators)
            kinds = [self._kind(o) for o in operands]
            for op in node.ops:
                if type(op) not in _CMP:
                    raise GraspdError(f"{self._where}: the operator {type(op).__name__} is not allowed in "
                                      f"{self.text!r}")
            for (a, ka), (b, kb) in zip(zip(operands, kinds), zip(operands[1:], kinds[1:])):
                if ka != kb:
                    metric = [o.id for o, k in ((a, ka), (b, kb)) if k == "bool" and isinstance(o, ast.Name)
                              and o.id not in _CONSTANTS]
                    if not metric:  # a number metric against true / false
                        raise GraspdError(f"{self._where}: {self._what(a if ka == 'number' else b)} is a number; "
                                          f"compare it with a number, not true/false, in {self.text!r}")
                    m = metric[0]
                    hint = f"write `{m}` or `{m}_passed == 6`" if m in ("hold", "mj_hold") else f"write `{m}` or `not {m}`"
                    raise GraspdError(f"{self._where}: {m!r} is true or false, it cannot be compared with a number in "
                                      f"{self.text!r}; {hint}")
        elif isinstance(node, (ast.Name, ast.Constant)):
            if self._kind(node) != "bool":
                raise GraspdError(f"{self._where}: {self._what(node)} is a number; compare it (e.g. "
                                  f"`{getattr(node, 'id', 'x')} < 1`) in {self.text!r}")
        else:
            raise GraspdError(f"{self._where}: {self._what(node)} is not allowed in the rule {self.text!r} (only "
                              f"comparisons of metric names and numbers, and, or, not)")

    # -- evaluation -------------------------------------------------------------------------
    def __call__(self, values: dict) -> bool:
        return bool(self._eval(self._tree, values))

    def _value(self, node, values):
        if isinstance(node, ast.Name):
            if node.id in _CONSTANTS:
                return _CONSTANTS[node.id]
            v = values.get(node.id)
            if v is None or (isinstance(v, float) and not math.isfinite(v)):
                return None
            return v
        if isinstance(node, ast.UnaryOp):
            return -node.operand.value if isinstance(node.op, ast.USub) else node.operand.value
        return node.value

    def _eval(self, node, values):
        if isinstance(node, ast.BoolOp):
            if isinstance(node.op, ast.And):
                return all(self._eval(v, values) for v in node.values)
            return any(self._eval(v, values) for v in node.values)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            return not self._eval(node.operand, values)
        if isinstance(node, ast.Compare):
            vals = [self._value(o, values) for o in [node.left] + list(node.comparators)]
            if any(v is None for v in vals):  # missing or not finite: every comparison is false
                return False
            return all(_CMP[type(op)](a, b) for op, a, b in zip(node.ops, vals, vals[1:]))
        v = self._value(node, values)  # a bare bool metric or constant
        return bool(v) if v is not None else False
