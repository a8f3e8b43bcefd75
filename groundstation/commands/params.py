"""`groundstation param list|get NAME|set NAME VALUE`: the vehicle's parameters."""

from __future__ import annotations

import argparse

from pymavlink.dialects.v20 import common as mavlink

from auvlink.cli import UserError
from groundstation.link import ParamValue, add_link_arguments, open_link


def _show(p: ParamValue) -> str:
    value = f"{p.value:g}" if p.type == mavlink.MAV_PARAM_TYPE_REAL32 else str(p.value)
    return f"{p.name:<16} {value}"


def _list(args: argparse.Namespace) -> int:
    with open_link(args) as link:
        values = link.param_list()
    for p in values:
        print(_show(p))
    return 0


def _get(args: argparse.Namespace) -> int:
    with open_link(args) as link:
        print(_show(link.param_get(args.name)))
    return 0


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise UserError(f"parameter value {text!r} is not a number") from None


def _set(args: argparse.Namespace) -> int:
    value = _number(args.value)
    with open_link(args) as link:
        print(_show(link.param_set(args.name, value)))
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add `param` and its list/get/set actions."""
    param = subparsers.add_parser("param", help="list, read or set parameters")
    actions = param.add_subparsers(dest="action", required=True, metavar="ACTION")
    p = actions.add_parser("list", help="print every parameter")
    p.set_defaults(func=_list)
    add_link_arguments(p)
    p = actions.add_parser("get", help="print one parameter")
    p.add_argument("name", metavar="NAME")
    p.set_defaults(func=_get)
    add_link_arguments(p)
    p = actions.add_parser("set", help="set a parameter (refused values are reported)")
    p.add_argument("name", metavar="NAME")
    p.add_argument("value", metavar="VALUE")
    p.set_defaults(func=_set)
    add_link_arguments(p)
